#pragma once
// y = x * W^T + b with an optional fused epilogue (GELU, or residual + LayerScale).
#include "graph/graph.hpp"

namespace longstream::graph::ops {

enum class LinearEpilogue { None, Gelu, ResidualScale };

struct LinearOptions {
  LinearEpilogue epilogue = LinearEpilogue::None;
  Tensor residual;  // ResidualScale: y = residual + gamma * (x W^T + b); may alias `out`
  Tensor gamma;     // [N]
  Tensor out;       // write here instead of a new tensor (rows x N block)
  int64_t out_ld = 0;  // row stride of `out` / `residual` in elements (0: N)
  int64_t x_ld = 0;    // row stride of x in elements (0: K)
};

// x: [M, K] (any leading dims are flattened into M), w: [N, K] f32 or f16, b: [N] or invalid.
Tensor linear(Graph& g, const Tensor& x, const Tensor& w, const Tensor& b, const LinearOptions& options = {});

}  // namespace longstream::graph::ops
