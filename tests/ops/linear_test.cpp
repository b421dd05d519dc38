// linear: register-blocked and shared-tiled GEMMs, f32 and f16 weights, fused
// epilogues, strided outputs, against a double-accumulating C++ reference.
#include <cmath>
#include <cstdlib>

#include "graph/ops/linear.hpp"
#include "tests/ops/op_harness.hpp"
#include "tests/reference/ops_reference.hpp"

namespace longstream::testing {
namespace {

using graph::DType;
using graph::Shape;
namespace ops = graph::ops;

struct LinearCase {
  int64_t M, N, K;
};

// Odd sizes, sizes that are not multiples of any tile (4x8, 64x64, BK 16), 1-sized edges.
const LinearCase kCases[] = {{1, 1, 1},   {1, 7, 3},    {5, 1, 9},    {3, 5, 4},     {17, 13, 31},
                             {64, 64, 64}, {65, 63, 17}, {33, 129, 8}, {100, 24, 257}, {407, 96, 64}};

class LinearTest : public DeviceTest, public ::testing::WithParamInterface<std::tuple<LinearCase, const char*, DType>> {
 protected:
  void SetUp() override {
    DeviceTest::SetUp();
    setenv("LONGSTREAM_GEMM", std::get<1>(GetParam()), 1);
  }
  void TearDown() override {
    unsetenv("LONGSTREAM_GEMM");
    DeviceTest::TearDown();
  }
};

TEST_P(LinearTest, MatchesReference) {
  auto [c, strategy, wdtype] = GetParam();
  auto x = random_values(size_t(c.M * c.K), 1);
  auto w = random_values(size_t(c.N * c.K), 2, 1.0f / std::sqrt(float(c.K)));
  auto b = random_values(size_t(c.N), 3, 0.1f);
  if (wdtype == DType::F16) w = round_to_half(w);
  OpRun run(ctx());
  auto tx = run.input(Shape{c.M, c.K}, x);
  auto tw = run.constant(Shape{c.N, c.K}, w, wdtype);
  auto tb = run.constant(Shape{c.N}, b);
  auto y = ops::linear(run.graph(), tx, tw, tb);
  auto y_gelu = ops::linear(run.graph(), tx, tw, tb, {.epilogue = ops::Epilogue::Gelu});
  auto y_nobias = ops::linear(run.graph(), tx, tw, {});
  auto out = run.run({y, y_gelu, y_nobias});
  auto ref = reference::linear(x, w, b, c.M, c.K, c.N);
  auto ref_nobias = reference::linear(x, w, {}, c.M, c.K, c.N);
  auto ref_gelu = reference::gelu_erf(ref);
  // fp32 accumulation over K terms: error grows like sqrt(K) ulps of the partial sums.
  const double tol = 2e-6 * std::sqrt(double(c.K)) + 1e-6;
  EXPECT_TENSOR_NEAR(out[0], ref, tol, tol, "linear");
  EXPECT_TENSOR_NEAR(out[1], ref_gelu, tol, tol, "linear+gelu");
  EXPECT_TENSOR_NEAR(out[2], ref_nobias, tol, tol, "linear no bias");
}

INSTANTIATE_TEST_SUITE_P(Shapes, LinearTest,
                         ::testing::Combine(::testing::ValuesIn(kCases), ::testing::Values("regblock", "tiled"),
                                            ::testing::Values(DType::F32, DType::F16)),
                         [](const auto& info) {
                           const auto& c = std::get<0>(info.param);
                           return std::to_string(c.M) + "x" + std::to_string(c.N) + "x" + std::to_string(c.K) + "_" +
                                  std::get<1>(info.param) + (std::get<2>(info.param) == DType::F16 ? "_f16w" : "_f32w");
                         });

TEST_F(DeviceTest, LinearResidualEpilogueInPlaceAndStridedOutput) {
  const int64_t M = 13, N = 10, K = 12, D = 2 * N + 3;
  auto x = random_values(size_t(M * K), 4);
  auto w = random_values(size_t(N * K), 5, 0.3f);
  auto b = random_values(size_t(N), 6, 0.1f);
  auto gamma = random_values(size_t(N), 7, 0.5f);
  auto base = random_values(size_t(M * D), 8);
  OpRun run(ctx());
  auto tx = run.input(Shape{M, K}, x);
  auto tw = run.constant(Shape{N, K}, w);
  auto tb = run.constant(Shape{N}, b);
  auto tg = run.constant(Shape{N}, gamma);
  auto wide = run.input(Shape{M, D}, base);
  // Columns [N + 3, 2N + 3) of `wide` get residual + gamma * linear, in place.
  graph::Tensor at = wide;
  at.offset += (N + 3) * 4;
  at.shape = Shape{M, N};
  ops::linear(run.graph(), tx, tw, tb,
              {.epilogue = ops::Epilogue::ResidualScale, .residual = at, .gamma = tg, .out = at, .out_ld = D});
  auto out = run.run({wide});
  auto lin = reference::linear(x, w, b, M, K, N);
  auto expect = base;
  for (int64_t m = 0; m < M; ++m)
    for (int64_t n = 0; n < N; ++n) expect[m * D + N + 3 + n] = base[m * D + N + 3 + n] + gamma[n] * lin[m * N + n];
  EXPECT_TENSOR_NEAR(out[0], expect, 1e-6, 1e-6, "linear residual strided");
}

// A weight larger than lavapipe's 128 MiB maxStorageBufferRange works unchanged,
// because kernels address tensors by device address, not through a binding.
TEST_F(DeviceTest, LinearWithA160MiBWeight) {
  const int64_t M = 3, N = 10240, K = 4096;  // 160 MiB of f32 weights
  ASSERT_GT(uint64_t(N * K * 4), ctx().device().caps().max_storage_buffer_range);
  std::vector<float> w(size_t(N * K));
  for (int64_t n = 0; n < N; ++n)
    for (int64_t k = 0; k < K; ++k) w[size_t(n * K + k)] = float((n * 7 + k * 13) % 17) / 17.0f - 0.5f;
  auto x = random_values(size_t(M * K), 9);
  OpRun run(ctx());
  auto tx = run.input(Shape{M, K}, x);
  auto tw = run.constant(Shape{N, K}, w);
  auto y = ops::linear(run.graph(), tx, tw, {});
  auto out = run.run({y});
  // Check the first and last rows of W (beyond 128 MiB) against the reference.
  for (int64_t n : {int64_t(0), int64_t(1), N / 2, N - 2, N - 1}) {
    for (int64_t m = 0; m < M; ++m) {
      double acc = 0;
      for (int64_t k = 0; k < K; ++k) acc += double(x[size_t(m * K + k)]) * w[size_t(n * K + k)];
      EXPECT_NEAR(out[0][size_t(m * N + n)], acc, 1e-3) << "m=" << m << " n=" << n;
    }
  }
}

}  // namespace
}  // namespace longstream::testing
