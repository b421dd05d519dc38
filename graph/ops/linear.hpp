#pragma once
// y = x * W^T + b (nn.Linear; W stored [N, K], f32 or f16) with an optional fused epilogue.
#include "graph/ops/gemm.hpp"

namespace longstream::graph::ops {

struct LinearOptions {
  Epilogue epilogue = Epilogue::None;
  Tensor residual;     // residual epilogues; may alias `out` (in-place residual update)
  Tensor gamma;        // ResidualScale: [N]
  Tensor out;          // write here instead of a new tensor (M x N block)
  int64_t out_ld = 0;  // row stride of `out` / `residual` in elements (0: N)
  int64_t x_ld = 0;    // row stride of x in elements (0: K); x then has shape [M, ...]
  // LayerNorm fused into the x loads (GemmArgs::ln_*; usually through layer_norm_linear).
  Tensor ln_stats, ln_gamma, ln_beta;
};

// x: [M, K] (leading dims are flattened into M), b: [N] or an invalid Tensor for none.
Tensor linear(Graph& g, const Tensor& x, const Tensor& w, const Tensor& b, const LinearOptions& options = {});

}  // namespace longstream::graph::ops
