#pragma once
// How far the predicted focal lengths are from given ones (known intrinsics), over a
// sequence: relative errors pred / given - 1 of fx and fy, for summary.json.
#include <istream>
#include <nlohmann/json.hpp>
#include <ostream>
#include <vector>

#include "engine/pose/camera.hpp"

namespace longstream::io {

class FocalErrorStats {
 public:
  void add(const pose::Intrinsics& predicted, const pose::Intrinsics& given);
  bool empty() const { return fx_.empty(); }
  // {"frames", "fx": {"mean_abs", "median_abs", "max_abs", "mean_signed"}, "fy": {...}},
  // relative errors (0.05 = 5 %).
  nlohmann::json report() const;
  void save(std::ostream& state) const;  // a checkpoint
  void restore(std::istream& state);

 private:
  std::vector<double> fx_, fy_;
};

}  // namespace longstream::io
