#include "graph/ops/dpt_activation.hpp"

#include <stdexcept>

#include "graph/workgroups.hpp"

namespace longstream::graph::ops {

DptActivation dpt_activation_from_name(const std::string& name) {
  if (name == "linear") return DptActivation::Linear;
  if (name == "exp") return DptActivation::Exp;
  if (name == "inv_log") return DptActivation::InvLog;
  if (name == "expp1") return DptActivation::ExpP1;
  throw std::invalid_argument("DPT activation '" + name + "' is not supported (linear, exp, inv_log, expp1)");
}

DptActivated dpt_activation(Graph& g, const Tensor& x, DptActivation act, DptActivation conf_act,
                                     const Tensor& scale) {
  if (x.dtype != DType::F32 || x.shape.rank < 1 || x.shape.last() < 2)
    throw std::invalid_argument("dpt_activation: expects an f32 [..., D] tensor with D >= 2, got " + x.shape.str());
  if (scale.valid() && scale.numel() != 1)
    throw std::invalid_argument("dpt_activation: scale must have one element, got " + scale.shape.str());
  const int64_t D = x.shape.last(), pixels = x.numel() / D;
  Shape values_shape = x.shape, conf_shape = x.shape;
  values_shape[x.shape.rank - 1] = D - 1;
  if (x.shape.rank == 1) {
    conf_shape = Shape{1};
  } else {
    conf_shape[x.shape.rank - 1] = 1;
    conf_shape.rank = x.shape.rank - 1;
  }
  DptActivated r{g.transient(values_shape), g.transient(conf_shape)};
  Node node;
  node.label = "dpt_activation";
  using S = shaders::dpt_activation;
  node.pipeline = vk::pipeline_key<S>({}, {.workgroup_size = 256,
                                           .ACT = static_cast<uint32_t>(act),
                                           .CONF_ACT = static_cast<uint32_t>(conf_act),
                                           .SCALED = scale.valid() ? 1u : 0u});
  node.set_push(S::Push{.x = node.address(x),
                        .values = node.address(r.values),
                        .conf = node.address(r.conf),
                        .scale = node.address(scale.valid() ? scale : x),
                        .pixels = static_cast<uint32_t>(pixels),
                        .channels = static_cast<uint32_t>(D)});
  node.reads = {x};
  if (scale.valid()) node.reads.push_back(scale);
  node.writes = {r.values, r.conf};
  node.bytes_moved = double(2 * x.bytes());
  split_groups(static_cast<uint64_t>(x.numel()), 256, node.groups);
  g.add(std::move(node));
  return r;
}

}  // namespace longstream::graph::ops
