#pragma once
// LayerNorm over K, then linear: a transformer block's pre-norm and the GEMM after it. With
// the kernel policy's fuse-ln, a statistics pass writes each row's (mean, rstd) and the GEMM
// normalises x as it loads it (linear_common.glsl, X_MODE 2), so the normalised rows are
// never written and read back; else a LayerNorm pass, then the GEMM.
#include "graph/ops/linear.hpp"

namespace longstream::graph::ops {

struct LayerNormAffine {
  Tensor gamma, beta;  // [K]
  float eps = 1e-5f;
};

// x: [M, K]; the result is linear(layer_norm(x), w, b, options).
Tensor layer_norm_linear(Graph& g, const Tensor& x, const LayerNormAffine& ln, const Tensor& w, const Tensor& b,
                         const LinearOptions& options = {});

}  // namespace longstream::graph::ops
