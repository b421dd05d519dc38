#pragma once
// Data movement along the token (row) axis and into channel ranges.
#include <vector>

#include "graph/graph.hpp"

namespace longstream::graph::ops {

// Copies a rows x cols block between strided 2D views (row strides in elements);
// converts between f32 and f16 when the dtypes differ.
void copy_block(Graph& g, const Tensor& src, int64_t src_ld, const Tensor& dst, int64_t dst_ld, int64_t rows,
                int64_t cols);
// A copy of `src` (same shape and dtype unless `dst` is given).
Tensor copy(Graph& g, const Tensor& src, Tensor dst = {});
// Rows [begin, begin + count) of a [T, ...] tensor as a new tensor.
Tensor slice_rows(Graph& g, const Tensor& src, int64_t begin, int64_t count);
// Concatenation along the leading (token) axis.
Tensor concat_rows(Graph& g, const std::vector<Tensor>& parts);
// Writes src [T, C] into columns [col, col + C) of dst [T, D].
void place_columns(Graph& g, const Tensor& src, const Tensor& dst, int64_t col);

}  // namespace longstream::graph::ops
