#include "io/formats/focal_error.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "io/formats/writer_state.hpp"

namespace longstream::io {
namespace {

nlohmann::json axis_report(std::vector<double> e) {
  double sum = 0, sum_abs = 0, max_abs = 0;
  for (double v : e) {
    sum += v;
    sum_abs += std::fabs(v);
    max_abs = std::max(max_abs, std::fabs(v));
  }
  for (double& v : e) v = std::fabs(v);
  std::sort(e.begin(), e.end());
  const size_t n = e.size();
  const double median = n % 2 ? e[n / 2] : (e[n / 2 - 1] + e[n / 2]) / 2;
  return {{"mean_abs", sum_abs / double(n)}, {"median_abs", median}, {"max_abs", max_abs}, {"mean_signed", sum / double(n)}};
}

}  // namespace

void FocalErrorStats::add(const pose::Intrinsics& predicted, const pose::Intrinsics& given) {
  fx_.push_back(double(predicted.fx) / double(given.fx) - 1);
  fy_.push_back(double(predicted.fy) / double(given.fy) - 1);
}

nlohmann::json FocalErrorStats::report() const {
  if (fx_.empty()) return nullptr;
  return {{"frames", fx_.size()}, {"fx", axis_report(fx_)}, {"fy", axis_report(fy_)},
          {"what", "predicted / given - 1, relative"}};
}

void FocalErrorStats::save(std::ostream& state) const {
  StateOut out(state);
  out.tag("FOCL");
  out.vec(fx_);
  out.vec(fy_);
}

void FocalErrorStats::restore(std::istream& state) {
  StateIn in(state);
  in.tag("FOCL");
  fx_ = in.vec<double>();
  fy_ = in.vec<double>();
  if (fx_.size() != fy_.size()) throw std::runtime_error("writer state: focal errors of fx and fy differ in count");
}

}  // namespace longstream::io
