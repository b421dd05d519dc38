#pragma once
// Tensor comparison with the golden tolerance form |x - ref| <= a*max|ref| + r*|ref|
// (../shared/golden/README.md section 10: a = r = 3e-5 for float32).
#include <cstddef>
#include <span>
#include <string>

namespace longstream::testing {

struct CompareResult {
  double max_abs_err = 0;     // max |x - ref|
  double max_abs_ref = 0;     // max |ref|
  double max_rel_err = 0;     // max |x - ref| / max|ref|
  size_t worst_index = 0;
  size_t violations = 0;      // elements outside the bound (NaN counts)
  bool ok() const { return violations == 0; }
  std::string describe(const std::string& label) const;
};

constexpr double kGoldenTol = 3e-5;

CompareResult compare(std::span<const float> actual, std::span<const float> ref,
                      double abs_coef = kGoldenTol, double rel_coef = kGoldenTol);
CompareResult compare(std::span<const double> actual, std::span<const double> ref,
                      double abs_coef, double rel_coef);

}  // namespace longstream::testing

// EXPECT that `actual` matches `ref` within the tolerance; prints the worst element.
#define EXPECT_TENSOR_NEAR(actual, ref, a, r, label)                                   \
  do {                                                                                 \
    auto _cmp = ::longstream::testing::compare((actual), (ref), (a), (r));            \
    EXPECT_TRUE(_cmp.ok()) << _cmp.describe(label);                                    \
  } while (0)
