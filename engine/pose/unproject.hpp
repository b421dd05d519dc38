#pragma once
// World points from depth maps and from the point head (spec section 10.5).
#include <span>
#include <vector>

#include "engine/pose/camera.hpp"

namespace longstream::pose {

// Depth H x W (row-major) -> world points H x W x 3, float32 like the official
// dpt_unproj: integer pixel coordinates (u = column, v = row, no +0.5),
// X_c = ((u - c_x) * d / f_x, (v - c_y) * d / f_y, d), X_w = R^T (X_c - t).
std::vector<float> unproject_depth_to_world(std::span<const float> depth, int height, int width,
                                            const Intrinsics& K, const CameraW2C& w2c);

// Point-head output (camera frame, N x 3) -> world: X_w = R^T (X - t), evaluated in
// float64 and rounded to float32, as the official export does.
std::vector<float> camera_points_to_world(std::span<const float> points_cam, const CameraW2C& w2c);

}  // namespace longstream::pose
