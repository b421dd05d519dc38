#pragma once
// Pointwise activations, resampling and small reductions.
#include "graph/graph.hpp"

namespace longstream::graph::ops {

enum class Unary : uint32_t { Silu = 0, Relu = 1, Gelu = 2, Exp = 3, InvLog = 4, ExpP1 = 5, ScaleBy = 6 };

struct UnaryOptions {
  Tensor out;
  int64_t rows = 0, cols = 0;      // 2D view (0: one row of x.numel())
  int64_t x_ld = 0, out_ld = 0;    // row strides (0: cols)
  Tensor scalar;                   // ScaleBy: a one-element device tensor
};

Tensor unary(Graph& g, Unary op, const Tensor& x, const UnaryOptions& options = {});

// Bilinear resize, align_corners = True, of an HWC map [H, W, C] to [out_h, out_w, C].
Tensor upsample_bilinear(Graph& g, const Tensor& x, int64_t out_h, int64_t out_w);

// Mean over `rows` rows of stride `ld` elements (first `cols` columns) -> [cols].
Tensor mean_rows(Graph& g, const Tensor& x, int64_t rows, int64_t cols, int64_t ld);

}  // namespace longstream::graph::ops
