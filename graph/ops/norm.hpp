#pragma once
// LayerNorm over the last axis and the AdaLN modulation that builds on it.
#include "graph/graph.hpp"

namespace longstream::graph::ops {

struct LayerNormOptions {
  Tensor out;
  int64_t x_ld = 0, out_ld = 0;  // row strides in elements (0: C)
  int64_t rows = 0;              // 0: x.numel() / C
};

// gamma/beta: [C], or both invalid for no affine.
Tensor layer_norm(Graph& g, const Tensor& x, int64_t C, const Tensor& gamma, const Tensor& beta, float eps,
                  const LayerNormOptions& options = {});
// The per-row (mean, rstd) of that LayerNorm, [rows, 2], for a GEMM that normalises x as
// it loads it (GemmArgs::ln_stats; see layer_norm_linear.hpp).
Tensor layer_norm_stats(Graph& g, const Tensor& x, int64_t C, float eps, const LayerNormOptions& options = {});
// y = gate * (LN0(x) * (1 + scale) + shift) + x, LN0 without affine; mod: [rows, 3C]
// holding (shift | scale | gate) per row.
Tensor adaln_modulate(Graph& g, const Tensor& x, const Tensor& mod, float eps, Tensor out = {});

}  // namespace longstream::graph::ops
