#include "engine/eval/gt_point_cloud.hpp"

#include <cmath>
#include <stdexcept>

namespace longstream::eval {

std::vector<float> depth_to_world_points(const Map2D<float>& depth, const Map2D<uint8_t>* keep_mask,
                                         const PinholeW2C& c) {
  if (keep_mask && (keep_mask->height != depth.height || keep_mask->width != depth.width))
    throw std::invalid_argument("ground-truth cloud: the sky mask's size differs from the depth's");
  std::vector<float> out;
  const auto& R = c.R;
  for (int y = 0; y < depth.height; ++y)
    for (int x = 0; x < depth.width; ++x) {
      const size_t i = size_t(y) * size_t(depth.width) + size_t(x);
      const double z = depth.values[i];
      if (!std::isfinite(z) || !(z > 0) || (keep_mask && keep_mask->values[i] == 0)) continue;
      const double p[3] = {z * ((double(x) - c.cx) / c.fx) - c.t[0], z * ((double(y) - c.cy) / c.fy) - c.t[1],
                           z - c.t[2]};
      for (int k = 0; k < 3; ++k) out.push_back(float(R[k] * p[0] + R[3 + k] * p[1] + R[6 + k] * p[2]));
    }
  return out;
}

void GtCloudBuilder::add_frame(const std::vector<float>& xyz) {
  const size_t n = xyz.size() / 3;
  if (n <= budget_) {
    xyz_.insert(xyz_.end(), xyz.begin(), xyz.end());
    return;
  }
  for (int64_t j : rng_.choice_without_replacement(int64_t(n), int64_t(budget_)))
    xyz_.insert(xyz_.end(), xyz.begin() + 3 * j, xyz.begin() + 3 * j + 3);
}

}  // namespace longstream::eval
