#include "graph/ops/pose_activation.hpp"

#include <stdexcept>

#include "graph/workgroups.hpp"

namespace longstream::graph::ops {

Tensor pose_activation(Graph& g, const Tensor& raw, const Tensor& scale) {
  if (raw.shape.last() != 9) throw std::invalid_argument("pose_activation: expects [rows, 9], got " + raw.shape.str());
  const int64_t rows = raw.numel() / 9;
  Tensor out = g.transient(Shape{rows, 9});
  Node node;
  node.label = "pose_activation";
  using S = shaders::pose_activation;
  node.pipeline = vk::pipeline_key<S>({}, {.workgroup_size = 64});
  node.set_push(S::Push{.x = node.address(raw),
                        .y = node.address(out),
                        .scale = node.address(scale.valid() ? scale : raw),
                        .rows = static_cast<uint32_t>(rows),
                        .has_scale = scale.valid() ? 1u : 0u});
  node.reads = {raw};
  if (scale.valid()) node.reads.push_back(scale);
  node.writes = {out};
  split_groups(static_cast<uint64_t>(rows), 64, node.groups);
  g.add(std::move(node));
  return out;
}

}  // namespace longstream::graph::ops
