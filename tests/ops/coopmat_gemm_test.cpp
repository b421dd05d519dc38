// The cooperative-matrix GEMM (emulated fragments) on inputs that are not f16-representable:
// x is rounded to f16 as it is staged, and so are f32 weights, so each output is within
//   |y - ref| <= 2^-11 * (rounded operands) * sum_k |x_k w_k| + the f32 GEMM bound
// (round to nearest: each rounded factor is off by at most 2^-11 of itself; the products
// are exact in f32). Also: activations beyond the f16 range are clamped to +-65504, not
// turned into infinities. (linear_test.cpp runs every epilogue and layout of this kernel
// on f16-exact inputs.)
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>

#include "graph/ops/linear.hpp"
#include "tests/ops/op_harness.hpp"
#include "tests/reference/ops_reference.hpp"

namespace longstream::testing {
namespace {

using graph::DType;
using graph::Shape;
namespace ops = graph::ops;

// The emulated fragments, and the real ones where the device has them (the device check).
class CoopmatGemmTest : public DeviceTest, public ::testing::WithParamInterface<const char*> {
 protected:
  void SetUp() override {
    DeviceTest::SetUp();
    LONGSTREAM_SKIP_WITHOUT_F16(ctx());
    if (std::string(GetParam()) == "gemm=coopmat") LONGSTREAM_SKIP_WITHOUT_COOPMAT(ctx());
    kernels_.emplace(ctx().device(), GetParam());
  }
  void TearDown() override {
    kernels_.reset();
    DeviceTest::TearDown();
  }
  std::optional<vk::ScopedKernelPolicy> kernels_;
};

TEST_P(CoopmatGemmTest, F32InputsStayWithinTheF16RoundingBound) {
  struct Case {
    int64_t M, N, K;
  };
  for (const Case c : {Case{37, 45, 257}, Case{70, 33, 1030}}) {
    for (DType wdtype : {DType::F32, DType::F16, DType::I8}) {
      if (wdtype == DType::I8 && !ctx().device().caps().storage_buffer_8bit) continue;
      SCOPED_TRACE(std::to_string(c.M) + "x" + std::to_string(c.N) + "x" + std::to_string(c.K) + " " +
                   graph::dtype_name(wdtype) + " weights");
      auto x = random_values(size_t(c.M * c.K), 41);
      auto w = random_values(size_t(c.N * c.K), 42, 1.0f / std::sqrt(float(c.K)));
      // Stored as f16 exactly, or as int8 codes (exact in f16) and f32 scales: only x is rounded.
      if (wdtype != DType::F32) w = as_stored(w, wdtype, c.N);
      auto b = random_values(size_t(c.N), 43, 0.1f);
      OpRun run(ctx());
      auto y = ops::linear(run.graph(), run.input(Shape{c.M, c.K}, x), run.constant(Shape{c.N, c.K}, w, wdtype),
                           run.constant(Shape{c.N}, b));
      auto out = run.run({y})[0];
      auto ref = reference::linear(x, w, b, c.M, c.K, c.N);
      const double rounded = wdtype == DType::F32 ? 2 : 1, f32 = 2e-6 * std::sqrt(double(c.K)) + 1e-6;
      double worst = 0, worst_abs = 0, max_ref = 0;
      for (int64_t m = 0; m < c.M; ++m)
        for (int64_t n = 0; n < c.N; ++n) {
          double sum_abs = 0;
          for (int64_t k = 0; k < c.K; ++k) sum_abs += std::fabs(double(x[size_t(m * c.K + k)]) * w[size_t(n * c.K + k)]);
          const size_t at = size_t(m * c.N + n);
          const double bound = std::ldexp(rounded * sum_abs, -11) + f32 * (1 + std::fabs(ref[at]));
          const double err = std::fabs(double(out[at]) - ref[at]);
          ASSERT_LE(err, bound) << "m " << m << " n " << n << ": " << out[at] << " vs " << ref[at];
          worst = std::max(worst, err / bound);
          worst_abs = std::max(worst_abs, err);
          max_ref = std::max(max_ref, std::fabs(double(ref[at])));
        }
      std::printf("  worst error %.3g of the bound, max abs %.3g (%.3g of max|ref|)\n", worst, worst_abs, worst_abs / max_ref);
      // The inputs really are rounded: an f32 kernel would stay near 1e-6 of max|ref|.
      EXPECT_GT(worst_abs / max_ref, 2e-5);
    }
  }
}

TEST_P(CoopmatGemmTest, ActivationsBeyondTheF16RangeAreClampedNotInfinite) {
  const int64_t M = 3, N = 5, K = 8;
  std::vector<float> x(size_t(M * K), 0.5f), w(size_t(N * K), 0.25f);
  x[0] = 1e6f;    // row 0: clamped to 65504
  x[K] = -1e9f;   // row 1: clamped to -65504
  OpRun run(ctx());
  auto out = run.run({ops::linear(run.graph(), run.input(Shape{M, K}, x), run.constant(Shape{N, K}, w), {})})[0];
  for (int64_t n = 0; n < N; ++n) {
    EXPECT_FLOAT_EQ(out[size_t(n)], 0.25f * (65504.0f + 0.5f * (K - 1)));
    EXPECT_FLOAT_EQ(out[size_t(N + n)], 0.25f * (-65504.0f + 0.5f * (K - 1)));
    EXPECT_FLOAT_EQ(out[size_t(2 * N + n)], 0.25f * 0.5f * K);
  }
}

INSTANTIATE_TEST_SUITE_P(Fragments, CoopmatGemmTest, ::testing::Values("gemm=coopmat-emulated", "gemm=coopmat"),
                         [](const auto& info) { return std::string(info.param) == "gemm=coopmat" ? "real" : "emulated"; });

}  // namespace
}  // namespace longstream::testing
