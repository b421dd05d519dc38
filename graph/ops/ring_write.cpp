#include "graph/ops/ring_write.hpp"

#include <stdexcept>

#include "graph/workgroups.hpp"

namespace longstream::graph::ops {

void ring_write(Graph& g, const RingWriteArgs& a) {
  Node node;
  node.label = "ring_write";
  const bool i8 = a.ring.dtype == DType::I8;
  if (i8 && (!a.scales.valid() || a.head_dim <= 0 || a.cols % a.head_dim != 0 ||
             a.scales.numel() < (a.anchor_rows + a.ring_rows) * (a.cols / a.head_dim)))
    throw std::invalid_argument("ring_write: an int8 ring needs scales for every head_dim run of its rows");
  using S = shaders::ring_write;
  node.pipeline = vk::pipeline_key<S>({.f16 = a.ring.dtype == DType::F16, .i8 = i8}, {.workgroup_size = 256});
  auto u = [](int64_t v) { return static_cast<uint32_t>(v); };
  node.set_push(S::Push{.src = node.address(a.src),
                        .ring = node.address(a.ring),
                        .slot = node.address(a.slot),
                        .scales = node.address(i8 ? a.scales : a.slot),
                        .rows = u(a.rows),
                        .cols = u(a.cols),
                        .src_ld = u(a.src_ld),
                        .ring_ld = u(a.ring_ld),
                        .anchor_rows = u(a.anchor_rows),
                        .ring_rows = u(a.ring_rows),
                        .head_dim = u(i8 ? a.head_dim : 1)});
  Tensor src = a.src;
  src.shape = Shape{(a.rows - 1) * a.src_ld + a.cols};
  node.reads = {src, a.slot};
  node.writes = {a.ring};
  if (i8) node.writes.push_back(a.scales);
  split_groups(static_cast<uint64_t>(a.rows * (i8 ? a.cols / a.head_dim : a.cols)), 256, node.groups);
  g.add(std::move(node));
}

}  // namespace longstream::graph::ops
