#include "graph/ops/ring_write.hpp"

#include <stdexcept>

#include "graph/kernel_choice.hpp"

namespace longstream::graph::ops {

void ring_write(Graph& g, const RingWriteArgs& a) {
  Node node;
  node.label = "ring_write";
  if (a.ring.dtype != DType::F32 && a.ring.dtype != DType::F16) throw std::invalid_argument("ring_write: the ring must be f32 or f16");
  node.pipeline = {a.ring.dtype == DType::F16 ? "ring_write_f16" : "ring_write", {256}};
  node.addresses = {a.src, a.ring, a.slot};
  auto u = [](int64_t v) { return static_cast<uint32_t>(v); };
  node.scalar(u(a.rows)).scalar(u(a.cols)).scalar(u(a.src_ld)).scalar(u(a.ring_ld)).scalar(u(a.anchor_rows)).scalar(u(a.ring_rows));
  Tensor src = a.src;
  src.shape = Shape{(a.rows - 1) * a.src_ld + a.cols};
  node.reads = {src, a.slot};
  node.writes = {a.ring};
  split_groups(static_cast<uint64_t>(a.rows * a.cols), 256, node.groups);
  g.add(std::move(node));
}

}  // namespace longstream::graph::ops
