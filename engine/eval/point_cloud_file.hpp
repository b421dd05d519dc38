#pragma once
// Reading a point cloud for evaluation: a predicted merged cloud or a ground-truth cloud,
// as .npy (an array whose last dimension is 3) or binary PLY.
#include <string>
#include <vector>

#include "engine/eval/point_cloud_metrics.hpp"

namespace longstream::eval {

// The points at the file's precision (PLY coordinates are read as float32). Throws
// std::runtime_error naming the file for another extension or a bad file.
std::vector<Point3d> read_point_cloud(const std::string& path);

}  // namespace longstream::eval
