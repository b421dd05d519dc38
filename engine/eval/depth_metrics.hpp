#pragma once
// Video-depth metrics as the official evaluation computes them (_evaluate_video_dpt,
// ../shared/golden/eval_dataset/README.md section 4.4): no scale or shift alignment, and
// pooled over every valid pixel of every frame (not a mean of per-frame values).
#include <cstddef>
#include <cstdint>
#include <optional>

#include "engine/eval/eval_grid.hpp"

namespace longstream::eval {

struct DepthMetrics {
  double abs_rel = 0;    // sum |pred - gt| / max(gt, 1e-6) / N
  double rel_delta = 0;  // #{max(g/p, p/g) < threshold} / N, p, g clipped at 1e-6
  double threshold = 1.25;
  size_t num_valid_pixels = 0;
  size_t num_frames = 0;
};

class DepthMetricsAccumulator {
 public:
  explicit DepthMetricsAccumulator(double threshold) : threshold_(threshold) {}

  // One frame, everything on the prediction's grid. Valid: finite gt > 0, keep mask > 0
  // (when given) and a finite prediction (which may be <= 0). Throws
  // std::invalid_argument when the sizes differ.
  void add_frame(const Map2D<float>& pred, const Map2D<float>& gt, const Map2D<uint8_t>* keep_mask);

  // std::nullopt when no frame was added or no pixel was valid.
  std::optional<DepthMetrics> result() const;

 private:
  double threshold_;
  double abs_rel_sum_ = 0;
  size_t hits_ = 0, valid_ = 0, frames_ = 0;
};

}  // namespace longstream::eval
