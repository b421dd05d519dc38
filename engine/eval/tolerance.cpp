#include "engine/eval/tolerance.hpp"

#include <cmath>
#include <sstream>

namespace longstream::eval {

std::string ToleranceResult::describe(const std::string& label) const {
  std::ostringstream out;
  out << label << ": " << violations << " elements out of tolerance; max abs err " << max_abs_err
      << " (max |ref| " << max_abs_ref << ", rel " << max_rel_err << ") at index " << worst_index;
  return out.str();
}

template <typename T>
static ToleranceResult compare_impl(std::span<const T> actual, std::span<const T> ref,
                                  double abs_coef, double rel_coef) {
  ToleranceResult r;
  if (actual.size() != ref.size()) {
    r.violations = actual.size() > ref.size() ? actual.size() : ref.size();
    r.max_abs_err = INFINITY;
    return r;
  }
  for (size_t i = 0; i < ref.size(); ++i) r.max_abs_ref = std::fmax(r.max_abs_ref, std::fabs(double(ref[i])));
  for (size_t i = 0; i < ref.size(); ++i) {
    double err = std::fabs(double(actual[i]) - double(ref[i]));
    double bound = abs_coef * r.max_abs_ref + rel_coef * std::fabs(double(ref[i]));
    if (!(err <= bound)) ++r.violations;
    if (std::isnan(err) || err > r.max_abs_err) {
      r.max_abs_err = std::isnan(err) ? INFINITY : err;
      r.worst_index = i;
    }
  }
  r.max_rel_err = r.max_abs_ref > 0 ? r.max_abs_err / r.max_abs_ref : r.max_abs_err;
  return r;
}

ToleranceResult compare_within(std::span<const float> a, std::span<const float> b, double ac, double rc) {
  return compare_impl(a, b, ac, rc);
}
ToleranceResult compare_within(std::span<const double> a, std::span<const double> b, double ac, double rc) {
  return compare_impl(a, b, ac, rc);
}

}  // namespace longstream::eval
