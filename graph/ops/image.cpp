#include "graph/ops/image.hpp"

#include <stdexcept>

#include "graph/workgroups.hpp"

namespace longstream::graph::ops {

Tensor normalize_image(Graph& g, const Tensor& images, const std::array<float, 3>& mean,
                       const std::array<float, 3>& stddev) {
  if (images.shape.rank != 4 || images.shape[1] != 3)
    throw std::invalid_argument("normalize_image: expects [S, 3, H, W], got " + images.shape.str());
  const int64_t S = images.shape[0], H = images.shape[2], W = images.shape[3];
  Tensor out = g.transient(Shape{S * H, W, 3});
  Node node;
  node.label = "normalize_image";
  using Shader = shaders::normalize_image;
  node.pipeline = vk::pipeline_key<Shader>({}, {.workgroup_size = 256});
  node.set_push(Shader::Push{.x = node.address(images),
                             .y = node.address(out),
                             .frames = static_cast<uint32_t>(S),
                             .H = static_cast<uint32_t>(H),
                             .W = static_cast<uint32_t>(W),
                             .mean0 = mean[0],
                             .mean1 = mean[1],
                             .mean2 = mean[2],
                             .std0 = stddev[0],
                             .std1 = stddev[1],
                             .std2 = stddev[2]});
  node.reads = {images};
  node.writes = {out};
  split_groups(static_cast<uint64_t>(images.numel()), 256, node.groups);
  g.add(std::move(node));
  return out;
}

}  // namespace longstream::graph::ops
