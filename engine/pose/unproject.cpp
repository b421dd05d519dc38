#include "engine/pose/unproject.hpp"

#include <stdexcept>
#include <string>

namespace longstream::pose {

std::vector<float> unproject_depth_to_world(std::span<const float> depth, int height, int width,
                                            const Intrinsics& K, const CameraW2C& w2c) {
  if (height <= 0 || width <= 0 || depth.size() != size_t(height) * size_t(width))
    throw std::invalid_argument("unproject_depth_to_world: depth has " + std::to_string(depth.size()) +
                                " values, expected " + std::to_string(height) + " x " + std::to_string(width));
  const Mat3& R = w2c.R;
  std::vector<float> out(depth.size() * 3);
  for (int v = 0; v < height; ++v) {
    for (int u = 0; u < width; ++u) {
      const size_t p = size_t(v) * size_t(width) + size_t(u);
      const float d = depth[p];
      const float xc = ((static_cast<float>(u) - K.cx) * d) / K.fx;
      const float yc = ((static_cast<float>(v) - K.cy) * d) / K.fy;
      const float a = xc - w2c.t[0], b = yc - w2c.t[1], c = d - w2c.t[2];
      for (int i = 0; i < 3; ++i) out[3 * p + i] = R[i] * a + R[3 + i] * b + R[6 + i] * c;
    }
  }
  return out;
}

std::vector<float> camera_points_to_world(std::span<const float> points, const CameraW2C& w2c) {
  if (points.size() % 3 != 0)
    throw std::invalid_argument("camera_points_to_world: " + std::to_string(points.size()) +
                                " values is not a multiple of 3");
  double R[9], t[3];
  for (int i = 0; i < 9; ++i) R[i] = w2c.R[i];
  for (int i = 0; i < 3; ++i) t[i] = w2c.t[i];
  std::vector<float> out(points.size());
  for (size_t p = 0; p < points.size(); p += 3) {
    const double a = double(points[p]) - t[0], b = double(points[p + 1]) - t[1],
                 c = double(points[p + 2]) - t[2];
    for (int i = 0; i < 3; ++i) out[p + i] = static_cast<float>(R[i] * a + R[3 + i] * b + R[6 + i] * c);
  }
  return out;
}

}  // namespace longstream::pose
