#pragma once
// Tensor comparison with the golden tolerance form |x - ref| <= a*max|ref| + r*|ref|
// (../shared/golden/README.md section 10: a = r = 3e-5 for a float32 engine). Used by
// `longstream verify` and by the tests.
#include <cstddef>
#include <span>
#include <string>

namespace longstream::eval {

struct ToleranceResult {
  double max_abs_err = 0;  // max |x - ref| (inf when sizes differ or NaN appears)
  double max_abs_ref = 0;  // max |ref|
  double max_rel_err = 0;  // max |x - ref| / max|ref|
  size_t worst_index = 0;
  size_t violations = 0;   // elements outside the bound (NaN counts)
  bool ok() const { return violations == 0; }
  std::string describe(const std::string& label) const;
};

constexpr double kGoldenTolerance = 3e-5;

ToleranceResult compare_within(std::span<const float> actual, std::span<const float> ref,
                               double abs_coef = kGoldenTolerance, double rel_coef = kGoldenTolerance);
ToleranceResult compare_within(std::span<const double> actual, std::span<const double> ref, double abs_coef,
                               double rel_coef);

}  // namespace longstream::eval
