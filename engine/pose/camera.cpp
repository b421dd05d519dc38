#include "engine/pose/camera.hpp"

#include <algorithm>
#include <cmath>

namespace longstream::pose {

std::array<float, 12> CameraW2C::as_3x4() const {
  return {R[0], R[1], R[2], t[0], R[3], R[4], R[5], t[1], R[6], R[7], R[8], t[2]};
}

CameraW2C CameraW2C::from_3x4(const float* m) {
  CameraW2C c;
  c.R = {m[0], m[1], m[2], m[4], m[5], m[6], m[8], m[9], m[10]};
  c.t = {m[3], m[7], m[11]};
  return c;
}

std::array<float, 9> Intrinsics::as_3x3() const { return {fx, 0, cx, 0, fy, cy, 0, 0, 1}; }

CameraW2C extrinsics_from_encoding(const PoseEncoding& enc) {
  CameraW2C c;
  c.R = quat_to_mat(Quat{enc[3], enc[4], enc[5], enc[6]});
  c.t = {enc[0], enc[1], enc[2]};
  return c;
}

namespace {

bool fov_invalid(float fov) { return !std::isfinite(fov) || std::fabs(fov) < 1e-6f; }

}  // namespace

Intrinsics intrinsics_from_encoding(const PoseEncoding& enc, int height, int width) {
  const double H = height, W = width;
  const double f_default = std::max(H, W) / 2.0;
  // The official fallback is a float32 tensor built from a Python float.
  const float default_fov_h = 2.0f * std::atan(static_cast<float>(H / (2.0 * f_default)));
  const float default_fov_w = 2.0f * std::atan(static_cast<float>(W / (2.0 * f_default)));
  const float fov_h = fov_invalid(enc[7]) ? default_fov_h : enc[7];
  const float fov_w = fov_invalid(enc[8]) ? default_fov_w : enc[8];
  Intrinsics k;
  k.fy = static_cast<float>(H / 2.0) / std::tan(fov_h / 2.0f);
  k.fx = static_cast<float>(W / 2.0) / std::tan(fov_w / 2.0f);
  k.cx = static_cast<float>(W / 2.0);
  k.cy = static_cast<float>(H / 2.0);
  return k;
}

Vec3d camera_center(const CameraW2C& w2c) { return camera_to_world(w2c).position; }

RigidC2W camera_to_world(const CameraW2C& w2c) {
  RigidC2W out;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) out.R[3 * i + j] = static_cast<double>(w2c.R[3 * j + i]);
  for (int i = 0; i < 3; ++i) {
    double s = 0;
    for (int k = 0; k < 3; ++k) s += out.R[3 * i + k] * static_cast<double>(w2c.t[k]);
    out.position[i] = -s;
  }
  return out;
}

}  // namespace longstream::pose
