#pragma once
// Ground-truth point clouds built from GT depth, intrinsics and extrinsics as the official
// evaluation builds them (_load_gt_pointcloud, ../shared/golden/eval_dataset/README.md
// section 4.7): at the depth map's own resolution, float64 unprojection, float32 storage,
// and a per-frame budget drawn from one generator shared by all frames.
#include <array>
#include <cstdint>
#include <vector>

#include "engine/eval/eval_grid.hpp"
#include "engine/eval/svd3.hpp"
#include "engine/random/numpy_generator.hpp"

namespace longstream::eval {

struct PinholeW2C {
  double fx = 0, fy = 0, cx = 0, cy = 0;
  Mat3d R{1, 0, 0, 0, 1, 0, 0, 0, 1};  // world -> camera
  std::array<double, 3> t{0, 0, 0};
};

// Valid pixels (finite depth > 0, keep mask > 0 when given; the mask must match the
// depth's size) in row-major order, each z * ((x - cx) / fx, (y - cy) / fy, 1) mapped to
// the world by R^T (p - t) and rounded to float32: N*3 floats.
std::vector<float> depth_to_world_points(const Map2D<float>& depth, const Map2D<uint8_t>* keep_mask,
                                         const PinholeW2C& camera);

class GtCloudBuilder {
 public:
  // per_frame_budget = (max_points * oversample) // number of images in the sequence.
  explicit GtCloudBuilder(size_t per_frame_budget) : budget_(per_frame_budget), rng_(0) {}

  // Appends a frame's points; over budget, keeps default_rng(0).choice(n, budget,
  // replace=False) of them in the generator's order (the generator is shared, so each
  // draw moves the next frame's).
  void add_frame(const std::vector<float>& xyz);
  const std::vector<float>& points() const { return xyz_; }
  size_t per_frame_budget() const { return budget_; }

 private:
  size_t budget_;
  random::NumpyGenerator rng_;
  std::vector<float> xyz_;
};

}  // namespace longstream::eval
