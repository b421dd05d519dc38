#include "engine/eval/depth_metrics.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace longstream::eval {

void DepthMetricsAccumulator::add_frame(const Map2D<float>& pred, const Map2D<float>& gt,
                                        const Map2D<uint8_t>* keep_mask) {
  if (pred.height != gt.height || pred.width != gt.width ||
      (keep_mask && (keep_mask->height != gt.height || keep_mask->width != gt.width)))
    throw std::invalid_argument("depth metrics: prediction, ground truth and mask sizes differ");
  for (size_t i = 0; i < gt.values.size(); ++i) {
    const double g = gt.values[i], p = pred.values[i];
    if (!std::isfinite(g) || !(g > 0) || !std::isfinite(p)) continue;
    if (keep_mask && keep_mask->values[i] == 0) continue;
    ++valid_;
    abs_rel_sum_ += std::fabs(p - g) / std::max(g, 1e-6);
    const double pc = std::max(p, 1e-6), gc = std::max(g, 1e-6);
    if (std::max(gc / pc, pc / gc) < threshold_) ++hits_;
  }
  ++frames_;
}

std::optional<DepthMetrics> DepthMetricsAccumulator::result() const {
  if (frames_ == 0 || valid_ == 0) return std::nullopt;
  DepthMetrics m;
  m.abs_rel = abs_rel_sum_ / double(valid_);
  m.rel_delta = double(hits_) / double(valid_);
  m.threshold = threshold_;
  m.num_valid_pixels = valid_;
  m.num_frames = frames_;
  return m;
}

}  // namespace longstream::eval
