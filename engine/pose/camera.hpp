#pragma once
// Pose encodings and the cameras they describe (spec sections 6.4, 10.4).
//
// A pose encoding is [t_x, t_y, t_z, q_x, q_y, q_z, q_w, fov_h, fov_w] (float32):
// translation, scalar-last quaternion and the vertical / horizontal field of view in
// radians. Cameras are world-to-camera (w2c), OpenCV axes (x right, y down, z forward).
#include <array>

#include "engine/pose/rotation.hpp"

namespace longstream::pose {

using PoseEncoding = std::array<float, 9>;
using Vec3 = std::array<float, 3>;
using Vec3d = std::array<double, 3>;

// x_cam = R * x_world + t.
struct CameraW2C {
  Mat3 R = identity3<float>();
  Vec3 t{0, 0, 0};
  std::array<float, 12> as_3x4() const;  // row-major [R | t]
  static CameraW2C from_3x4(const float* rows12);
};

// Pixel intrinsics of the model input (principal point at the image centre).
struct Intrinsics {
  float fx = 1, fy = 1, cx = 0, cy = 0;
  std::array<float, 9> as_3x3() const;  // [[fx 0 cx] [0 fy cy] [0 0 1]]
};

// Camera-to-world rigid motion in float64 (trajectory export, evaluation).
struct RigidC2W {
  Mat3T<double> R = identity3<double>();
  Vec3d position{0, 0, 0};
};

// E = [quat_to_mat(q) | t] (float32).
CameraW2C extrinsics_from_encoding(const PoseEncoding& enc);

// f_y = (H/2)/tan(fov_h/2), f_x = (W/2)/tan(fov_w/2), c = (W/2, H/2), float32. A
// non-finite or |fov| < 1e-6 field of view is replaced by 2*atan(size/(2*f0)) with
// f0 = max(H, W)/2, as the official code does.
Intrinsics intrinsics_from_encoding(const PoseEncoding& enc, int height, int width);

// Camera centre c = -R^T t, computed in float64 from the float32 values.
Vec3d camera_center(const CameraW2C& w2c);

// Inverse of the w2c camera in float64: R_c2w = R^T, position = -R^T t.
RigidC2W camera_to_world(const CameraW2C& w2c);

}  // namespace longstream::pose
