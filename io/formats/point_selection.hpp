#pragma once
// Which pixels of a frame become points: the one place where masks and confidence
// filters are applied, so the per-frame PLY files, the merged clouds and the COLMAP
// export (and later GLB and the viewer) select the same points.
//
//   candidates = keep (a mask: 0 = drop; empty = every pixel)
//   threshold  = max(min_confidence, the P-th percentile of the candidates' confidences)
//   selected   = candidates with confidence >= threshold (NaN never passes)
// The percentile is NumPy's default (linear interpolation between the sorted values),
// per frame, over the candidates only, so P = 30 drops the 30 % least confident of the
// points the mask left (VGGT's demo takes the percentile the same way, per scene).
#include <cstdint>
#include <span>
#include <vector>

namespace longstream::io {

struct PointFilter {
  float min_confidence = 0;  // absolute threshold
  double percentile = 0;     // 0 = off, else in (0, 100]
  bool uses_confidence() const { return min_confidence > 0 || percentile > 0; }
};

// NumPy's np.percentile(values, p) (method "linear"); values must not be empty.
double linear_percentile(std::vector<float> values, double p);

// A keep mask (1 = point) for the frame's n pixels. conf: n values, or empty when the
// filter does not use confidence (then the result is `keep`, or all ones). Throws
// std::invalid_argument on inconsistent sizes or a filter that needs missing confidences.
std::vector<uint8_t> select_points(const PointFilter& filter, std::span<const float> conf,
                                   std::span<const uint8_t> keep, size_t n);

}  // namespace longstream::io
