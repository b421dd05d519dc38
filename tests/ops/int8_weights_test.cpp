// Int8 weights (issue 31) against the f32 weights they quantise, in every GEMM family:
// with per-row scales s_n = max_k |w[n][k]| / 127 and round-to-nearest codes, each weight is
// off by at most s_n / 2, so each output is within
//   |y_int8 - y_f32| <= (s_n / 2) * sum_k |x_k| + the family's own bound
// (the f32 GEMM bound; on cooperative matrices also x rounded to f16: 2^-11 sum_k |x_k w_k|).
// linear_test.cpp checks the kernels against the dequantised weights exactly; this checks
// that the quantisation is the one stated. Also: the device tensor's round trip, and the
// refusals (a view of an int8 weight, a device without 8-bit storage).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>

#include "graph/int8_matrix.hpp"
#include "graph/ops/conv.hpp"
#include "graph/ops/linear.hpp"
#include "runtime/vk_error.hpp"
#include "tests/ops/gemm_strategies.hpp"
#include "tests/ops/op_harness.hpp"
#include "tests/reference/ops_reference.hpp"

namespace longstream::testing {
namespace {

using graph::DType;
using graph::Shape;
namespace ops = graph::ops;

class Int8WeightsTest : public DeviceTest, public ::testing::WithParamInterface<Strategy> {
 protected:
  void SetUp() override {
    DeviceTest::SetUp();
    LONGSTREAM_SKIP_WITHOUT_INT8(ctx());
    if (GetParam().f16_inputs) LONGSTREAM_SKIP_WITHOUT_F16(ctx());
    if (GetParam().tensor_cores) LONGSTREAM_SKIP_WITHOUT_COOPMAT(ctx());
    kernels_.emplace(ctx().device(), GetParam().kernels);
  }
  void TearDown() override {
    kernels_.reset();
    DeviceTest::TearDown();
  }
  std::optional<vk::ScopedKernelPolicy> kernels_;
};

// Linear layers (K odd, K = 4 mod 8, K = 0 mod 8: one, four and eight codes a load) and a
// 3x3 conv, int8 weights against f32 weights, within the bound above.
TEST_P(Int8WeightsTest, WithinTheQuantisationStepOfTheF32Weights) {
  struct Case {
    int64_t M, N, K;
  };
  const double x_rounding = GetParam().f16_inputs ? std::ldexp(1.0, -11) : 0;
  double worst = 0;
  for (const Case c : {Case{7, 5, 33}, Case{29, 41, 100}, Case{50, 70, 1024}}) {
    SCOPED_TRACE(std::to_string(c.M) + "x" + std::to_string(c.N) + "x" + std::to_string(c.K));
    auto x = random_values(size_t(c.M * c.K), 51);
    auto w = random_values(size_t(c.N * c.K), 52, 1.0f / std::sqrt(float(c.K)));
    if (GetParam().f16_inputs) x = round_to_half(x);
    auto b = random_values(size_t(c.N), 53, 0.1f);
    OpRun run(ctx());
    auto y = ops::linear(run.graph(), run.input(Shape{c.M, c.K}, x), run.constant(Shape{c.N, c.K}, w, DType::I8),
                         run.constant(Shape{c.N}, b));
    auto out = run.run({y})[0];
    const auto ref = reference::linear(x, w, b, c.M, c.K, c.N);
    const auto q = numeric::quantize_rows(w, c.N);
    const double f32 = 2e-6 * std::sqrt(double(c.K)) + 1e-6;
    for (int64_t m = 0; m < c.M; ++m)
      for (int64_t n = 0; n < c.N; ++n) {
        double sum_x = 0, sum_xw = 0;
        for (int64_t k = 0; k < c.K; ++k) {
          sum_x += std::fabs(double(x[size_t(m * c.K + k)]));
          sum_xw += std::fabs(double(x[size_t(m * c.K + k)]) * w[size_t(n * c.K + k)]);
        }
        const size_t at = size_t(m * c.N + n);
        const double bound = q.scales[size_t(n)] / 2 * sum_x + x_rounding * sum_xw + f32 * (1 + std::fabs(ref[at]));
        const double err = std::fabs(double(out[at]) - ref[at]);
        ASSERT_LE(err, bound) << "m " << m << " n " << n << ": " << out[at] << " vs " << ref[at];
        worst = std::max(worst, err / bound);
      }
  }
  {
    SCOPED_TRACE("conv 3x3");
    const int64_t H = 9, W = 7, cin = 16, cout = 12, K = 9 * cin;
    auto x = random_values(size_t(H * W * cin), 54);
    auto w = random_values(size_t(cout * K), 55, 1.0f / std::sqrt(float(K)));  // [cout, ky, kx, cin]
    if (GetParam().f16_inputs) x = round_to_half(x);
    OpRun run(ctx());
    auto out = run.run({ops::conv2d(run.graph(), run.input(Shape{H, W, cin}, x),
                                    run.constant(Shape{cout, 3, 3, cin}, w, DType::I8), {}, {.pad = 1})})[0];
    const auto q = numeric::quantize_rows(w, cout);
    for (int64_t oy = 0; oy < H; ++oy)
      for (int64_t ox = 0; ox < W; ++ox)
        for (int64_t o = 0; o < cout; ++o) {
          double acc = 0, sum_x = 0, sum_xw = 0;
          for (int64_t ky = 0; ky < 3; ++ky)
            for (int64_t kx = 0; kx < 3; ++kx) {
              const int64_t iy = oy + ky - 1, ix = ox + kx - 1;
              if (iy < 0 || ix < 0 || iy >= H || ix >= W) continue;
              for (int64_t ci = 0; ci < cin; ++ci) {
                const double xv = x[size_t((iy * W + ix) * cin + ci)], wv = w[size_t(((o * 3 + ky) * 3 + kx) * cin + ci)];
                acc += xv * wv;
                sum_x += std::fabs(xv);
                sum_xw += std::fabs(xv * wv);
              }
            }
          const size_t at = size_t((oy * W + ox) * cout + o);
          const double bound = q.scales[size_t(o)] / 2 * sum_x + x_rounding * sum_xw +
                               (2e-6 * std::sqrt(double(K)) + 1e-6) * (1 + std::fabs(acc));
          ASSERT_LE(std::fabs(out[at] - acc), bound) << "pixel " << oy << "," << ox << " channel " << o;
          worst = std::max(worst, std::fabs(out[at] - acc) / bound);
        }
  }
  std::printf("  worst error %.3g of the bound\n", worst);
  EXPECT_GT(worst, 0.01);  // the weights really are quantised
}

INSTANTIATE_TEST_SUITE_P(Families, Int8WeightsTest, ::testing::ValuesIn(kStrategies),
                         [](const auto& info) { return std::string(info.param.name); });

TEST_F(DeviceTest, Int8TensorHoldsCodesAndRowScales) {
  LONGSTREAM_SKIP_WITHOUT_INT8(ctx());
  std::vector<float> w = random_values(3 * 37, 61);
  for (int k = 0; k < 37; ++k) w[size_t(37 + k)] = 0.0f;  // an all-zero row
  graph::DeviceTensor t(ctx(), Shape{3, 37}, DType::I8, "w");
  EXPECT_EQ(t.bytes(), graph::int8_scales_offset(3 * 37) + 3 * sizeof(float));
  t.upload(ctx(), w);
  const auto back = t.download(ctx());
  const auto q = numeric::quantize_rows(w, 3);
  EXPECT_EQ(back, numeric::dequantize_rows(q));
  for (size_t i = 0; i < w.size(); ++i) ASSERT_LE(std::fabs(back[i] - w[i]), q.scales[i / 37] / 2 * (1 + 1e-6));
  for (int k = 0; k < 37; ++k) EXPECT_EQ(back[size_t(37 + k)], 0.0f);
}

TEST_F(DeviceTest, Int8WeightViewsAreRefused) {
  LONGSTREAM_SKIP_WITHOUT_INT8(ctx());
  OpRun run(ctx());
  graph::Tensor w = run.constant(Shape{8, 16}, random_values(8 * 16, 62), DType::I8);
  auto x = run.input(Shape{2, 16}, random_values(32, 63));
  EXPECT_THROW(ops::linear(run.graph(), x, w.rows(1, 4), {}), std::invalid_argument);
}

// Without storageBuffer8BitAccess (SwiftShader) an int8 tensor is refused with the feature's
// name, never quietly replaced.
TEST_F(DeviceTest, Int8NeedsEightBitStorage) {
  if (ctx().device().caps().storage_buffer_8bit) GTEST_SKIP() << ctx().device().caps().name << " has 8-bit storage";
  try {
    graph::DeviceTensor t(ctx(), Shape{4, 4}, DType::I8, "w");
    FAIL() << "an int8 tensor was created without 8-bit storage";
  } catch (const vk::DeviceUnsupported& e) {
    EXPECT_NE(std::string(e.what()).find("storageBuffer8BitAccess"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace longstream::testing
