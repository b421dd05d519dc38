#pragma once
// Trajectory errors: ATE after Umeyama alignment (spec section 11.2, official
// ate_rmse) and RPE over consecutive pairs.
#include <cstddef>
#include <span>
#include <vector>

#include "engine/eval/alignment.hpp"

namespace longstream::eval {

struct ErrorStats {
  double rmse = 0, mean = 0, median = 0, max = 0;
  size_t count = 0;
};

// rmse = sqrt(mean(e^2)), mean, median (mean of the two middle values for even
// counts, as NumPy), max. Empty input gives zeros.
ErrorStats error_stats(std::vector<double> errors);

struct AteResult {
  Similarity alignment;  // maps predicted centres onto ground truth
  ErrorStats error;      // e_i = |alignment(pred_i) - gt_i|
  bool align_scale = true;
};

// Camera centres in matching order (pred[i] <-> gt[i]).
AteResult absolute_trajectory_error(std::span<const Vec3d> pred_centers,
                                    std::span<const Vec3d> gt_centers, bool align_scale);

// Camera-to-world pose in float64.
struct PoseC2W {
  Mat3d R{1, 0, 0, 0, 1, 0, 0, 0, 1};
  Vec3d position{0, 0, 0};
};

struct RpeResult {
  ErrorStats translation;   // same unit as the ground truth
  ErrorStats rotation_deg;  // degrees
  size_t delta = 1;
};

// Relative pose error with frame delta 1 (evo's "RPE, delta 1 frame, all pairs"):
// the prediction is first mapped with `alignment` (R_i <- R_a R_i, p_i <- alignment(p_i)),
// then for every consecutive pair i, i+1 of the matched lists
//   Q = G_i^-1 G_{i+1} (ground truth), P = P_i^-1 P_{i+1} (prediction), E = Q^-1 P,
// the translation error is |trans(E)| and the rotation error the angle of rot(E).
// With a Sim(3) alignment the scale is applied to the predicted positions, so the
// translation error is in ground-truth units.
RpeResult relative_pose_error(std::span<const PoseC2W> pred, std::span<const PoseC2W> gt,
                              const Similarity& alignment);

}  // namespace longstream::eval
