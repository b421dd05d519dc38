#include "graph/ops/image.hpp"

#include <stdexcept>

#include "graph/kernel_choice.hpp"

namespace longstream::graph::ops {

Tensor normalize_image(Graph& g, const Tensor& images, const std::array<float, 3>& mean,
                       const std::array<float, 3>& stddev) {
  if (images.shape.rank != 4 || images.shape[1] != 3)
    throw std::invalid_argument("normalize_image: expects [S, 3, H, W], got " + images.shape.str());
  const int64_t S = images.shape[0], H = images.shape[2], W = images.shape[3];
  Tensor out = g.transient(Shape{S * H, W, 3});
  Node node;
  node.label = "normalize_image";
  node.pipeline = {"normalize_image", {256}};
  node.addresses = {images, out};
  node.scalar(static_cast<uint32_t>(S)).scalar(static_cast<uint32_t>(H)).scalar(static_cast<uint32_t>(W));
  for (float m : mean) node.scalar(m);
  for (float s : stddev) node.scalar(s);
  node.reads = {images};
  node.writes = {out};
  split_groups(static_cast<uint64_t>(images.numel()), 256, node.groups);
  g.add(std::move(node));
  return out;
}

}  // namespace longstream::graph::ops
