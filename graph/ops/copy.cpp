#include "graph/ops/copy.hpp"

#include <stdexcept>

#include "graph/workgroups.hpp"

namespace longstream::graph::ops {

void copy_block(Graph& g, const Tensor& src, int64_t src_ld, const Tensor& dst, int64_t dst_ld, int64_t rows,
                int64_t cols) {
  if (rows == 0 || cols == 0) return;
  if (src.dtype == DType::F16 && dst.dtype == DType::F16) throw std::invalid_argument("copy: f16 -> f16 unsupported");
  Node node;
  node.label = "copy";
  using S = shaders::copy2d;
  node.pipeline = vk::pipeline_key<S>({.f16src = src.dtype == DType::F16, .f16dst = dst.dtype == DType::F16},
                                      {.workgroup_size = 256});
  node.set_push(S::Push{.src = node.address(src),
                        .dst = node.address(dst),
                        .rows = static_cast<uint32_t>(rows),
                        .cols = static_cast<uint32_t>(cols),
                        .src_ld = static_cast<uint32_t>(src_ld),
                        .dst_ld = static_cast<uint32_t>(dst_ld)});
  Tensor src_span = src, dst_span = dst;
  src_span.shape = Shape{(rows - 1) * src_ld + cols};
  dst_span.shape = Shape{(rows - 1) * dst_ld + cols};
  node.reads = {src_span};
  node.writes = {dst_span};
  node.bytes_moved = double(rows * cols) * double(element_size(src.dtype) + element_size(dst.dtype));
  split_groups(static_cast<uint64_t>(rows * cols), 256, node.groups);
  g.add(std::move(node));
}

Tensor copy(Graph& g, const Tensor& src, Tensor dst) {
  if (!dst.valid()) dst = g.transient(src.shape, src.dtype);
  if (dst.numel() != src.numel()) throw std::invalid_argument("copy: " + src.shape.str() + " -> " + dst.shape.str());
  copy_block(g, src, src.numel(), dst, dst.numel(), 1, src.numel());
  return dst;
}

Tensor slice_rows(Graph& g, const Tensor& src, int64_t begin, int64_t count) {
  return copy(g, src.rows(begin, count));
}

Tensor concat_rows(Graph& g, const std::vector<Tensor>& parts) {
  if (parts.empty()) throw std::invalid_argument("concat of nothing");
  Shape shape = parts[0].shape;
  int64_t rows = 0;
  for (const auto& t : parts) {
    if (t.shape.row_elements() != shape.row_elements() || t.dtype != parts[0].dtype)
      throw std::invalid_argument("concat_rows: " + t.shape.str() + " does not match " + shape.str());
    rows += t.shape[0];
  }
  shape[0] = rows;
  Tensor out = g.transient(shape, parts[0].dtype);
  int64_t at = 0;
  for (const auto& t : parts) {
    copy(g, t, out.rows(at, t.shape[0]));
    at += t.shape[0];
  }
  return out;
}

void place_columns(Graph& g, const Tensor& src, const Tensor& dst, int64_t col) {
  const int64_t T = src.shape[0], C = src.shape.row_elements(), D = dst.shape.row_elements();
  if (dst.shape[0] != T || col + C > D) throw std::invalid_argument("place_columns: " + src.shape.str() + " into " + dst.shape.str());
  Tensor at = dst;
  at.offset += static_cast<uint64_t>(col) * element_size(dst.dtype);
  copy_block(g, src, C, at, D, T, C);
}

}  // namespace longstream::graph::ops
