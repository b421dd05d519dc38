#include "cli/latency_stats.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace longstream::cli {

double LatencyStats::percentile(double p) const {
  if (values_.empty()) return 0;
  std::vector<double> v = values_;
  std::sort(v.begin(), v.end());
  const double pos = std::clamp(p, 0.0, 100.0) / 100.0 * double(v.size() - 1);
  const size_t lo = size_t(std::floor(pos)), hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (pos - double(lo)) * (v[hi] - v[lo]);
}

double LatencyStats::max() const { return values_.empty() ? 0 : *std::max_element(values_.begin(), values_.end()); }

double LatencyStats::mean() const {
  return values_.empty() ? 0 : std::accumulate(values_.begin(), values_.end(), 0.0) / double(values_.size());
}

nlohmann::json LatencyStats::to_json() const {
  return {{"frames", count()}, {"mean_ms", mean()}, {"p50_ms", percentile(50)}, {"p95_ms", percentile(95)},
          {"max_ms", max()}};
}

}  // namespace longstream::cli
