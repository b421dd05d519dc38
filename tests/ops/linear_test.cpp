// linear: register-blocked (with and without subgroup shuffles, with texel-buffer loads, with 64-bit integer loads
// and with their no-int64 variants, as on devices without shaderInt64), shared-tiled and
// cooperative-matrix GEMMs (the emulated fragments; f16-representable inputs, so that only
// the kernel's f32 error is measured: the rounding of f32 inputs is tested in
// coopmat_gemm_test.cpp), f32, f16 and int8 weights (skipped where f16 or 8-bit storage is
// unavailable; int8 against the reference on the dequantised weights, codes * row scales,
// which the kernels see exactly, so the f32 bound holds: the quantisation error itself is
// bounded in int8_weights_test.cpp),
// every fused epilogue, strided and offset views, the GEMM's conv modes, against
// double-accumulating C++ references.
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <optional>

#include "graph/ops/conv.hpp"
#include "graph/ops/linear.hpp"
#include "tests/ops/gemm_strategies.hpp"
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

// Odd sizes, sizes that are not multiples of any tile (register blocks of 24 rows x 8-32
// columns with k chunks of 8, 64x64 with BK 16), 1-sized edges; K odd, K = 2 mod 4 and
// K = 0 mod 4 (scalar, f32-pair and f16-quad loads), chunk tails, M below one tile.
const LinearCase kCases[] = {{1, 1, 1},     {1, 7, 3},    {5, 1, 9},     {3, 5, 4},     {17, 13, 31},
                             {64, 64, 64},  {65, 63, 17}, {33, 129, 8},  {100, 24, 257}, {407, 96, 64},
                             {6, 50, 36},   {30, 33, 132}, {50, 70, 1030}, {47, 129, 40}, {24, 24, 2}};

// The values a strategy's kernel sees exactly.
std::vector<float> exact_for(const Strategy& s, std::vector<float> v) { return s.f16_inputs ? round_to_half(std::move(v)) : v; }

class LinearTest : public DeviceTest, public ::testing::WithParamInterface<std::tuple<LinearCase, Strategy, DType>> {
 protected:
  void SetUp() override {
    DeviceTest::SetUp();
    if (std::get<2>(GetParam()) == DType::F16 || std::get<1>(GetParam()).f16_inputs) LONGSTREAM_SKIP_WITHOUT_F16(ctx());
    if (std::get<2>(GetParam()) == DType::I8) LONGSTREAM_SKIP_WITHOUT_INT8(ctx());
    if (std::get<1>(GetParam()).tensor_cores) LONGSTREAM_SKIP_WITHOUT_COOPMAT(ctx());
    kernels_.emplace(ctx().device(), std::get<1>(GetParam()).kernels);
  }
  void TearDown() override {
    kernels_.reset();
    DeviceTest::TearDown();
  }
  std::optional<vk::ScopedKernelPolicy> kernels_;
};

TEST_P(LinearTest, MatchesReference) {
  auto [c, strategy, wdtype] = GetParam();
  auto x = exact_for(strategy, random_values(size_t(c.M * c.K), 1));
  auto w = exact_for(strategy, random_values(size_t(c.N * c.K), 2, 1.0f / std::sqrt(float(c.K))));
  auto b = random_values(size_t(c.N), 3, 0.1f);
  w = as_stored(w, wdtype, c.N);
  OpRun run(ctx());
  auto tx = run.input(Shape{c.M, c.K}, x);
  auto tw = run.constant(Shape{c.N, c.K}, w, wdtype);
  auto tb = run.constant(Shape{c.N}, b);
  auto y = ops::linear(run.graph(), tx, tw, tb);
  auto y_gelu = ops::linear(run.graph(), tx, tw, tb, {.epilogue = ops::Epilogue::Gelu});
  auto y_nobias = ops::linear(run.graph(), tx, tw, {});
  auto res = random_values(size_t(c.M * c.N), 4);
  auto tres = run.input(Shape{c.M, c.N}, res);
  auto y_relu = ops::linear(run.graph(), tx, tw, tb, {.epilogue = ops::Epilogue::Relu});
  auto y_res = ops::linear(run.graph(), tx, tw, tb, {.epilogue = ops::Epilogue::Residual, .residual = tres});
  auto y_relu_res = ops::linear(run.graph(), tx, tw, {}, {.epilogue = ops::Epilogue::ReluResidual, .residual = tres});
  auto out = run.run({y, y_gelu, y_nobias, y_relu, y_res, y_relu_res});
  auto ref = reference::linear(x, w, b, c.M, c.K, c.N);
  auto ref_nobias = reference::linear(x, w, {}, c.M, c.K, c.N);
  auto ref_gelu = reference::gelu_erf(ref);
  auto ref_relu = ref, ref_res = ref, ref_relu_res = ref_nobias;
  for (size_t i = 0; i < ref.size(); ++i) {
    ref_relu[i] = std::max(ref[i], 0.0f);
    ref_res[i] = res[i] + ref[i];
    ref_relu_res[i] = std::max(res[i], 0.0f) + ref_nobias[i];
  }
  // fp32 accumulation over K terms: error grows like sqrt(K) ulps of the partial sums.
  const double tol = 2e-6 * std::sqrt(double(c.K)) + 1e-6;
  EXPECT_TENSOR_NEAR(out[0], ref, tol, tol, "linear");
  EXPECT_TENSOR_NEAR(out[1], ref_gelu, tol, tol, "linear+gelu");
  EXPECT_TENSOR_NEAR(out[2], ref_nobias, tol, tol, "linear no bias");
  EXPECT_TENSOR_NEAR(out[3], ref_relu, tol, tol, "linear+relu");
  EXPECT_TENSOR_NEAR(out[4], ref_res, tol, tol, "linear+residual");
  EXPECT_TENSOR_NEAR(out[5], ref_relu_res, tol, tol, "linear+relu(residual)");
}

INSTANTIATE_TEST_SUITE_P(Shapes, LinearTest,
                         ::testing::Combine(::testing::ValuesIn(kCases), ::testing::ValuesIn(kStrategies),
                                            ::testing::Values(DType::F32, DType::F16, DType::I8)),
                         [](const auto& info) {
                           const auto& c = std::get<0>(info.param);
                           return std::to_string(c.M) + "x" + std::to_string(c.N) + "x" + std::to_string(c.K) + "_" +
                                  std::get<1>(info.param).name + weight_suffix(std::get<2>(info.param));
                         });

// Views the register-blocked kernel must read with scalar loads (odd row strides, x or W
// at an offset that is not 8-byte aligned) or may read with 64-bit loads (even strides,
// 8-byte aligned offsets), for every strategy and weight dtype.
class LinearViewTest : public DeviceTest, public ::testing::WithParamInterface<std::tuple<Strategy, DType>> {
 protected:
  void SetUp() override {
    DeviceTest::SetUp();
    if (std::get<1>(GetParam()) == DType::F16 || std::get<0>(GetParam()).f16_inputs) LONGSTREAM_SKIP_WITHOUT_F16(ctx());
    if (std::get<1>(GetParam()) == DType::I8) LONGSTREAM_SKIP_WITHOUT_INT8(ctx());
    if (std::get<0>(GetParam()).tensor_cores) LONGSTREAM_SKIP_WITHOUT_COOPMAT(ctx());
    kernels_.emplace(ctx().device(), std::get<0>(GetParam()).kernels);
  }
  void TearDown() override {
    kernels_.reset();
    DeviceTest::TearDown();
  }
  std::optional<vk::ScopedKernelPolicy> kernels_;
};

TEST_P(LinearViewTest, StridedRowsAndOffsetViews) {
  const auto& [strategy, wdtype] = GetParam();
  const int64_t M = 29, N = 40, K = 36;
  struct View {
    int64_t x_ld, x_skip, w_skip;  // x row stride; elements skipped before x and before W
  };
  for (View v : {View{K, 0, 0}, View{K + 1, 0, 0}, View{K + 2, 0, 0}, View{K, 1, 0}, View{K, 0, 1}, View{K + 2, 2, 4}}) {
    if (wdtype == DType::I8 && v.w_skip) continue;  // an int8 weight is a whole tensor (its scales follow it)
    SCOPED_TRACE("x_ld " + std::to_string(v.x_ld) + " x_skip " + std::to_string(v.x_skip) + " w_skip " + std::to_string(v.w_skip));
    auto xs = exact_for(strategy, random_values(size_t(v.x_skip + M * v.x_ld), 11));
    auto ws = exact_for(strategy, random_values(size_t(v.w_skip + N * K), 12, 1.0f / std::sqrt(float(K))));
    const Shape w_shape = wdtype == DType::I8 ? Shape{N, K} : Shape{v.w_skip + N * K};
    ws = as_stored(ws, wdtype, w_shape[0]);
    OpRun run(ctx());
    graph::Tensor x = run.input(Shape{v.x_skip + M * v.x_ld}, xs);
    x.offset += uint64_t(v.x_skip) * 4;
    x.shape = Shape{M, v.x_ld};
    graph::Tensor w = run.constant(w_shape, ws, wdtype);
    w.offset += uint64_t(v.w_skip) * graph::element_size(wdtype);
    w.shape = Shape{N, K};
    auto out = run.run({ops::linear(run.graph(), x, w, {}, {.x_ld = v.x_ld})});
    std::vector<float> expect(size_t(M * N));
    for (int64_t m = 0; m < M; ++m)
      for (int64_t n = 0; n < N; ++n) {
        double acc = 0;
        for (int64_t k = 0; k < K; ++k) acc += double(xs[size_t(v.x_skip + m * v.x_ld + k)]) * ws[size_t(v.w_skip + n * K + k)];
        expect[size_t(m * N + n)] = float(acc);
      }
    EXPECT_TENSOR_NEAR(out[0], expect, 2e-5, 2e-5, "linear on views");
  }
}

// The GEMM's conv modes with f16 and f32 weights: implicit im2col (Cin odd, 2 mod 4 and
// 0 mod 4; stride 1 and 2; ReLU prologue, relu-residual and GELU epilogues) and the pixel
// shuffle of a transposed conv, against a direct HWC reference.
TEST_P(LinearViewTest, ConvModes) {
  const auto& [strategy, wdtype] = GetParam();
  struct Conv {
    int64_t H, W, cin, cout, k, stride, pad;
  };
  for (Conv c : {Conv{7, 9, 3, 10, 3, 1, 1}, Conv{9, 6, 6, 33, 3, 2, 1}, Conv{5, 11, 12, 16, 3, 1, 1}, Conv{6, 5, 20, 9, 1, 1, 0}}) {
    SCOPED_TRACE("conv cin " + std::to_string(c.cin) + " cout " + std::to_string(c.cout) + " stride " + std::to_string(c.stride));
    const int64_t K = c.k * c.k * c.cin, ho = (c.H + 2 * c.pad - c.k) / c.stride + 1, wo = (c.W + 2 * c.pad - c.k) / c.stride + 1;
    auto x = exact_for(strategy, random_values(size_t(c.H * c.W * c.cin), 21));  // HWC
    auto w = exact_for(strategy, random_values(size_t(c.cout * K), 22, 1.0f / std::sqrt(float(K))));  // [cout, ky, kx, cin]
    auto b = random_values(size_t(c.cout), 23, 0.1f);
    auto res = random_values(size_t(ho * wo * c.cout), 24);
    w = as_stored(w, wdtype, c.cout);
    OpRun run(ctx());
    auto tx = run.input(Shape{c.H, c.W, c.cin}, x);
    auto tw = run.constant(Shape{c.cout, c.k, c.k, c.cin}, w, wdtype);
    auto tb = run.constant(Shape{c.cout}, b);
    auto tres = run.input(Shape{ho, wo, c.cout}, res);
    auto gelu = ops::conv2d(run.graph(), tx, tw, tb, {.stride = c.stride, .pad = c.pad, .epilogue = ops::Epilogue::Gelu});
    auto rcu = ops::conv2d(run.graph(), tx, tw, tb,
                           {.stride = c.stride, .pad = c.pad, .relu_input = true, .epilogue = ops::Epilogue::ReluResidual, .residual = tres});
    auto out = run.run({gelu, rcu});
    std::vector<float> conv(size_t(ho * wo * c.cout)), conv_relu(conv.size());
    for (int64_t oy = 0; oy < ho; ++oy)
      for (int64_t ox = 0; ox < wo; ++ox)
        for (int64_t o = 0; o < c.cout; ++o) {
          double acc = b[size_t(o)], acc_relu = b[size_t(o)];
          for (int64_t ky = 0; ky < c.k; ++ky)
            for (int64_t kx = 0; kx < c.k; ++kx) {
              const int64_t iy = oy * c.stride + ky - c.pad, ix = ox * c.stride + kx - c.pad;
              if (iy < 0 || ix < 0 || iy >= c.H || ix >= c.W) continue;
              for (int64_t ci = 0; ci < c.cin; ++ci) {
                const double xv = x[size_t((iy * c.W + ix) * c.cin + ci)], wv = w[size_t(((o * c.k + ky) * c.k + kx) * c.cin + ci)];
                acc += xv * wv;
                acc_relu += std::max(xv, 0.0) * wv;
              }
            }
          const size_t at = size_t((oy * wo + ox) * c.cout + o);
          conv[at] = float(acc);
          conv_relu[at] = float(std::max(double(res[at]), 0.0) + acc_relu);
        }
    const double tol = 2e-6 * std::sqrt(double(K)) + 1e-6;
    EXPECT_TENSOR_NEAR(out[0], reference::gelu_erf(conv), tol, tol, "conv + gelu");
    EXPECT_TENSOR_NEAR(out[1], conv_relu, tol, tol, "conv relu-in, relu-residual");
  }
  for (int64_t cin : {5, 6, 8}) {  // transposed conv, kernel = stride = 2: the pixel-shuffle output
    SCOPED_TRACE("conv_transpose cin " + std::to_string(cin));
    const int64_t H = 5, W = 7, s = 2, cout = 9, N = s * s * cout;
    auto x = exact_for(strategy, random_values(size_t(H * W * cin), 31));
    auto w = exact_for(strategy, random_values(size_t(N * cin), 32, 0.5f));  // [(a*s + b)*cout + o, cin]
    auto b = random_values(size_t(cout), 33, 0.1f);
    w = as_stored(w, wdtype, N);
    OpRun run(ctx());
    auto tx = run.input(Shape{H, W, cin}, x);
    auto out = run.run({ops::conv_transpose2d(run.graph(), tx, run.constant(Shape{N, cin}, w, wdtype), run.constant(Shape{cout}, b), s)});
    std::vector<float> expect(size_t(H * s * W * s * cout));
    for (int64_t i = 0; i < H; ++i)
      for (int64_t j = 0; j < W; ++j)
        for (int64_t n = 0; n < N; ++n) {
          const int64_t o = n % cout, ab = n / cout, a = ab / s, bb = ab % s;
          double acc = b[size_t(o)];
          for (int64_t ci = 0; ci < cin; ++ci) acc += double(x[size_t((i * W + j) * cin + ci)]) * w[size_t(n * cin + ci)];
          expect[size_t(((s * i + a) * W * s + (s * j + bb)) * cout + o)] = float(acc);
        }
    EXPECT_TENSOR_NEAR(out[0], expect, 1e-5, 1e-5, "conv_transpose");
  }
}

INSTANTIATE_TEST_SUITE_P(Strategies, LinearViewTest,
                         ::testing::Combine(::testing::ValuesIn(kStrategies),
                                            ::testing::Values(DType::F32, DType::F16, DType::I8)),
                         [](const auto& info) {
                           return std::string(std::get<0>(info.param).name) + weight_suffix(std::get<1>(info.param));
                         });

// The layer-scale residual epilogue (res + gamma * (acc + b)) in place on a strided output.
TEST_P(LinearViewTest, LayerScaleResidualInPlaceOnAStridedOutput) {
  const auto& [strategy, wdtype] = GetParam();
  const int64_t M = 13, N = 10, K = 12, D = 2 * N + 3;
  auto x = exact_for(strategy, random_values(size_t(M * K), 4));
  auto w = as_stored(exact_for(strategy, round_to_half(random_values(size_t(N * K), 5, 0.3f))), wdtype, N);
  auto b = random_values(size_t(N), 6, 0.1f);
  auto gamma = random_values(size_t(N), 7, 0.5f);
  auto base = random_values(size_t(M * D), 8);
  OpRun run(ctx());
  auto tx = run.input(Shape{M, K}, x);
  auto tw = run.constant(Shape{N, K}, w, wdtype);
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
// because kernels address tensors by device address, not through a binding. (Where the
// range is larger, as SwiftShader's 1 GiB, equal to its largest allocation, there is no
// tensor beyond it to test.)
TEST_F(DeviceTest, LinearWithA160MiBWeight) {
  const int64_t M = 3, N = 10240, K = 4096;  // 160 MiB of f32 weights
  const uint64_t range = ctx().device().caps().max_storage_buffer_range;
  if (uint64_t(N * K * 4) <= range)
    GTEST_SKIP() << "maxStorageBufferRange is " << range / (1024 * 1024) << " MiB here: a 160 MiB weight is within it";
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
