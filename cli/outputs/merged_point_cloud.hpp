#pragma once
// The merged point cloud (points/<branch>_full.{ply,npy}) collected frame by frame
// with bounded memory: points below a confidence threshold are dropped, and once more
// than `budget` points were offered a uniform reservoir sample of `budget` is kept.
// While the total stays within the budget the result is exactly the concatenation in
// frame order, as the official export; above it the subset is random (seeded), but
// not NumPy's default_rng choice, so not the official subset.
#include <cstdint>
#include <random>
#include <span>
#include <string>
#include <vector>

namespace longstream::cli {

class MergedPointCloud {
 public:
  MergedPointCloud(size_t budget, float min_confidence, uint64_t seed);

  // xyz: N*3; rgb: N*3 or empty; conf: N or empty (no threshold); keep: N or empty
  // (0 = drop, e.g. sky). Non-finite points are dropped.
  void add(std::span<const float> xyz, std::span<const uint8_t> rgb, std::span<const float> conf,
           std::span<const uint8_t> keep);

  size_t size() const { return xyz_.size() / 3; }
  uint64_t offered() const { return offered_; }  // points that passed the filters
  const std::vector<float>& xyz() const { return xyz_; }
  const std::vector<uint8_t>& rgb() const { return rgb_; }

  // Writes <stem>.ply and <stem>.npy (N x 3 float32).
  void write(const std::string& stem) const;

 private:
  size_t budget_;
  float min_conf_;
  std::mt19937_64 rng_;
  uint64_t offered_ = 0;
  bool has_colour_ = true;
  std::vector<float> xyz_;
  std::vector<uint8_t> rgb_;
};

}  // namespace longstream::cli
