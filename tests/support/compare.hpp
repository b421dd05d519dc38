#pragma once
// Tensor comparison for tests: the engine's golden-tolerance check (engine/eval/tolerance.hpp)
// plus a gtest macro that prints the worst element.
#include <span>

#include "engine/eval/tolerance.hpp"

namespace longstream::testing {

using CompareResult = eval::ToleranceResult;
constexpr double kGoldenTol = eval::kGoldenTolerance;

inline CompareResult compare(std::span<const float> actual, std::span<const float> ref, double abs_coef = kGoldenTol,
                             double rel_coef = kGoldenTol) {
  return eval::compare_within(actual, ref, abs_coef, rel_coef);
}
inline CompareResult compare(std::span<const double> actual, std::span<const double> ref, double abs_coef,
                             double rel_coef) {
  return eval::compare_within(actual, ref, abs_coef, rel_coef);
}

}  // namespace longstream::testing

// EXPECT that `actual` matches `ref` within the tolerance; prints the worst element.
#define EXPECT_TENSOR_NEAR(actual, ref, a, r, label)                                   \
  do {                                                                                 \
    auto _cmp = ::longstream::testing::compare((actual), (ref), (a), (r));            \
    EXPECT_TRUE(_cmp.ok()) << _cmp.describe(label);                                    \
  } while (0)
