#pragma once
// Model-input preparation on the device.
#include <array>

#include "graph/graph.hpp"

namespace longstream::graph::ops {

// [S, 3, H, W] images in [0, 1] -> normalised HWC stack [S*H, W, 3].
Tensor normalize_image(Graph& g, const Tensor& images, const std::array<float, 3>& mean,
                       const std::array<float, 3>& stddev);

}  // namespace longstream::graph::ops
