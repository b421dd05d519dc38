#include "cli/outputs/merged_point_cloud.hpp"

#include <cmath>
#include <stdexcept>

#include "cli/outputs/npy_file.hpp"
#include "cli/outputs/ply_file.hpp"

namespace longstream::cli {

MergedPointCloud::MergedPointCloud(size_t budget, float min_confidence, uint64_t seed)
    : budget_(budget), min_conf_(min_confidence), rng_(seed) {}

void MergedPointCloud::add(std::span<const float> xyz, std::span<const uint8_t> rgb, std::span<const float> conf,
                           std::span<const uint8_t> keep) {
  const size_t n = xyz.size() / 3;
  if (xyz.size() % 3 || (!rgb.empty() && rgb.size() != 3 * n) || (!conf.empty() && conf.size() != n) ||
      (!keep.empty() && keep.size() != n))
    throw std::invalid_argument("MergedPointCloud::add: inconsistent array sizes");
  if (rgb.empty()) has_colour_ = false;
  for (size_t i = 0; i < n; ++i) {
    if (!keep.empty() && keep[i] == 0) continue;
    if (!conf.empty() && !(conf[i] >= min_conf_)) continue;
    const float* p = &xyz[3 * i];
    if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2])) continue;
    size_t slot;
    if (offered_ < budget_) {
      slot = size();
      xyz_.insert(xyz_.end(), p, p + 3);
      rgb_.resize(xyz_.size());
    } else {
      std::uniform_int_distribution<uint64_t> pick(0, offered_);
      const uint64_t j = pick(rng_);
      if (j >= budget_) {
        ++offered_;
        continue;
      }
      slot = size_t(j);
      std::copy(p, p + 3, xyz_.begin() + 3 * slot);
    }
    for (int c = 0; c < 3; ++c) rgb_[3 * slot + c] = rgb.empty() ? 0 : rgb[3 * i + c];
    ++offered_;
  }
}

void MergedPointCloud::write(const std::string& stem) const {
  write_ply(stem + ".ply", xyz_, has_colour_ ? std::span<const uint8_t>(rgb_) : std::span<const uint8_t>());
  write_npy_f32(stem + ".npy", {int64_t(size()), 3}, xyz_);
}

}  // namespace longstream::cli
