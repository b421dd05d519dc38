#pragma once
// Capture-to-result latencies of a run, summarised for summary.json: count, mean, p50,
// p95 and max in milliseconds. Percentiles interpolate linearly between the sorted
// values (NumPy's default), so p50 of {1, 2, 3, 4} is 2.5.
#include <cstddef>
#include <vector>

#include <nlohmann/json.hpp>

namespace longstream::cli {

class LatencyStats {
 public:
  void add(double ms) { values_.push_back(ms); }
  size_t count() const { return values_.size(); }
  const std::vector<double>& values() const { return values_; }
  // p in [0, 100]; 0 when empty.
  double percentile(double p) const;
  double max() const;
  double mean() const;
  // {"frames", "mean_ms", "p50_ms", "p95_ms", "max_ms"}.
  nlohmann::json to_json() const;

 private:
  std::vector<double> values_;
};

}  // namespace longstream::cli
