#pragma once
#include "graph/graph.hpp"

namespace longstream::graph::ops {

// [rows, 9] raw pose encodings -> [t * scale, q / |q|, relu(fov)]; scale: [1] or invalid.
Tensor pose_activation(Graph& g, const Tensor& raw, const Tensor& scale = {});

}  // namespace longstream::graph::ops
