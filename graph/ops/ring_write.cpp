#include "graph/ops/ring_write.hpp"

#include <stdexcept>

#include "graph/workgroups.hpp"

namespace longstream::graph::ops {

void ring_write(Graph& g, const RingWriteArgs& a) {
  Node node;
  node.label = "ring_write";
  if (a.ring.dtype != DType::F32 && a.ring.dtype != DType::F16) throw std::invalid_argument("ring_write: the ring must be f32 or f16");
  using S = shaders::ring_write;
  node.pipeline = vk::pipeline_key<S>({.f16 = a.ring.dtype == DType::F16}, {.workgroup_size = 256});
  auto u = [](int64_t v) { return static_cast<uint32_t>(v); };
  node.set_push(S::Push{.src = node.address(a.src),
                        .ring = node.address(a.ring),
                        .slot = node.address(a.slot),
                        .rows = u(a.rows),
                        .cols = u(a.cols),
                        .src_ld = u(a.src_ld),
                        .ring_ld = u(a.ring_ld),
                        .anchor_rows = u(a.anchor_rows),
                        .ring_rows = u(a.ring_rows)});
  Tensor src = a.src;
  src.shape = Shape{(a.rows - 1) * a.src_ld + a.cols};
  node.reads = {src, a.slot};
  node.writes = {a.ring};
  split_groups(static_cast<uint64_t>(a.rows * a.cols), 256, node.groups);
  g.add(std::move(node));
}

}  // namespace longstream::graph::ops
