#include "io/formats/point_selection.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace longstream::io {

double linear_percentile(std::vector<float> values, double p) {
  if (values.empty()) throw std::invalid_argument("linear_percentile of no values");
  if (!(p >= 0 && p <= 100)) throw std::invalid_argument("percentile must be in [0, 100]");
  const double pos = (double(values.size()) - 1) * p / 100.0;
  const size_t lo = size_t(std::floor(pos));
  const size_t hi = std::min(values.size() - 1, lo + 1);
  std::nth_element(values.begin(), values.begin() + std::ptrdiff_t(lo), values.end());
  const double a = values[lo];
  if (hi == lo) return a;
  const double b = *std::min_element(values.begin() + std::ptrdiff_t(lo) + 1, values.end());
  const double t = pos - double(lo);
  // NumPy's _lerp: a + (b - a) t, evaluated from the nearer end.
  return t >= 0.5 ? b - (b - a) * (1 - t) : a + (b - a) * t;
}

std::vector<uint8_t> select_points(const PointFilter& filter, std::span<const float> conf,
                                   std::span<const uint8_t> keep, size_t n) {
  if (!keep.empty() && keep.size() != n)
    throw std::invalid_argument("select_points: mask has " + std::to_string(keep.size()) + " values for " +
                                std::to_string(n) + " pixels");
  std::vector<uint8_t> out(n, 1);
  for (size_t i = 0; i < keep.size(); ++i) out[i] = keep[i] != 0;
  if (!filter.uses_confidence()) return out;
  if (conf.size() != n)
    throw std::invalid_argument("select_points: a confidence filter needs " + std::to_string(n) +
                                " confidences, got " + std::to_string(conf.size()));
  double threshold = filter.min_confidence;
  if (filter.percentile > 0) {
    std::vector<float> candidates;
    for (size_t i = 0; i < n; ++i)
      if (out[i] && std::isfinite(conf[i])) candidates.push_back(conf[i]);
    if (!candidates.empty()) threshold = std::max(threshold, linear_percentile(std::move(candidates), filter.percentile));
  }
  for (size_t i = 0; i < n; ++i)
    if (!(double(conf[i]) >= threshold)) out[i] = 0;
  return out;
}

}  // namespace longstream::io
