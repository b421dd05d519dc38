// LayerNorm fused into the next GEMM's x loads (layer_norm_linear with fuse-ln=on: a
// statistics pass, then the GEMM normalising x as it loads it) in every GEMM family,
// against the C++ references composed (LayerNorm in double, then the double-accumulating
// linear), on shapes that are not multiples of any tile, odd K (scalar loads) and even K
// (64-bit loads), f32, f16 and int8 weights (int8 against the dequantised weights the
// kernels see exactly); and fuse-ln=off through the same op.
#include <algorithm>
#include <cmath>

#include "graph/ops/layer_norm_linear.hpp"
#include "tests/ops/op_harness.hpp"
#include "tests/reference/ops_reference.hpp"

namespace longstream::testing {
namespace {

using graph::DType;
using graph::Shape;
namespace ops = graph::ops;

struct LnCase {
  int64_t M, N, K;
};
// M below one register tile, rows past 24 and 64 (tile tails), one column; K odd (scalar
// loads), K = 2 mod 4 over several k chunks (64-bit loads, f16 W in pairs). (Each shape is
// its own register-blocked pipeline: few shapes keep the test's CI time down.) K = 0 mod 8:
// int8 codes in 64-bit loads of eight.
const LnCase kLnCases[] = {{5, 1, 9}, {25, 33, 31}, {61, 70, 130}, {26, 19, 72}};

// f16_inputs: the kernel rounds the normalised x (and f32 W) to f16 as it stages them.
struct LnStrategy {
  const char* name;
  const char* kernels;
  bool f16_inputs = false;
  bool tensor_cores = false;
};
const LnStrategy kLnStrategies[] = {{"regblock", "gemm=regblock"},
                                    {"regblock_texel", "gemm=regblock-texel"},
                                    {"regblock_noint64", "gemm=regblock,int64=off"},
                                    {"regblock_nosubgroups", "gemm=regblock-nosubgroups"},
                                    {"tiled", "gemm=tiled"},
                                    {"coopmat_emulated", "gemm=coopmat-emulated", true},
                                    {"coopmat", "gemm=coopmat", true, true}};

class LayerNormLinearTest : public DeviceTest,
                            public ::testing::WithParamInterface<std::tuple<LnCase, LnStrategy, DType, bool>> {};

TEST_P(LayerNormLinearTest, MatchesLayerNormThenLinear) {
  const auto [c, strategy, wdtype, fuse] = GetParam();
  if (wdtype == DType::F16 || strategy.f16_inputs) LONGSTREAM_SKIP_WITHOUT_F16(ctx());
  if (wdtype == DType::I8) LONGSTREAM_SKIP_WITHOUT_INT8(ctx());
  if (strategy.tensor_cores) LONGSTREAM_SKIP_WITHOUT_COOPMAT(ctx());
  vk::ScopedKernelPolicy kernels(ctx().device(), std::string(strategy.kernels) + (fuse ? ",fuse-ln=on" : ",fuse-ln=off"));
  // Rows with a large mean (the residual stream's), so that a wrong mean shows.
  auto x = random_values(size_t(c.M * c.K), 31, 2.0f);
  for (int64_t m = 0; m < c.M; ++m)
    for (int64_t k = 0; k < c.K; ++k) x[size_t(m * c.K + k)] += 3.0f * float(m % 5) - 4.0f;
  auto gamma = random_values(size_t(c.K), 32), beta = random_values(size_t(c.K), 33, 0.5f);
  auto w = random_values(size_t(c.N * c.K), 34, 1.0f / std::sqrt(float(c.K)));
  if (wdtype == DType::F16 || strategy.f16_inputs) w = round_to_half(w);
  if (wdtype == DType::I8) w = round_to_int8_rows(w, c.N);  // its codes are exact in f16 too
  auto b = random_values(size_t(c.N), 35, 0.1f);
  const float eps = 1e-6f;

  OpRun run(ctx());
  auto tx = run.input(Shape{c.M, c.K}, x);
  auto tw = run.constant(Shape{c.N, c.K}, w, wdtype);
  auto tb = run.constant(Shape{c.N}, b);
  const ops::LayerNormAffine ln{run.constant(Shape{c.K}, gamma), run.constant(Shape{c.K}, beta), eps};
  auto y = ops::layer_norm_linear(run.graph(), tx, ln, tw, tb);
  auto y_gelu = ops::layer_norm_linear(run.graph(), tx, ln, tw, tb, {.epilogue = ops::Epilogue::Gelu});
  int stats = 0, norms = 0;
  for (const auto& node : run.graph().nodes()) {
    stats += node.label == "layer_norm_stats";
    norms += node.label == "layer_norm";
  }
  EXPECT_EQ(stats, fuse ? 2 : 0);
  EXPECT_EQ(norms, fuse ? 0 : 2);
  auto out = run.run({y, y_gelu});

  const auto normed = reference::layer_norm(x, size_t(c.M), size_t(c.K), gamma, beta, eps);
  const auto ref = reference::linear(normed, w, b, size_t(c.M), size_t(c.K), size_t(c.N));
  const auto ref_gelu = reference::gelu_erf(ref);
  const double tol = 2e-6 * std::sqrt(double(c.K)) + 1e-6;  // the GEMM's f32 bound (docs/numerics.md)
  if (!strategy.f16_inputs) {
    EXPECT_TENSOR_NEAR(out[0], ref, tol, tol, "layer_norm_linear");
    EXPECT_TENSOR_NEAR(out[1], ref_gelu, tol, tol, "layer_norm_linear+gelu");
    return;
  }
  // The normalised x rounded to f16 when staged: per output 2^-10 sum_k |x_k w_k| on top of
  // the f32 bound (the cooperative-matrix GEMM's bound, docs/numerics.md). GELU is 1.13-Lipschitz.
  double max_ref = 0;
  for (float r : ref) max_ref = std::max(max_ref, double(std::fabs(r)));
  for (int64_t m = 0; m < c.M; ++m)
    for (int64_t n = 0; n < c.N; ++n) {
      double mass = 0;
      for (int64_t k = 0; k < c.K; ++k) mass += std::fabs(double(normed[size_t(m * c.K + k)]) * w[size_t(n * c.K + k)]);
      const size_t at = size_t(m * c.N + n);
      const double bound = std::ldexp(mass, -10) + tol * (max_ref + std::fabs(ref[at]));
      ASSERT_LE(std::fabs(out[0][at] - ref[at]), bound) << "row " << m << ", column " << n;
      ASSERT_LE(std::fabs(out[1][at] - ref_gelu[at]), 1.13 * bound + 1e-6) << "gelu row " << m << ", column " << n;
    }
}

auto ln_case_name = [](const auto& info) {
  const auto& c = std::get<0>(info.param);
  return std::to_string(c.M) + "x" + std::to_string(c.N) + "x" + std::to_string(c.K) + "_" + std::get<1>(info.param).name +
         weight_suffix(std::get<2>(info.param)) + (std::get<3>(info.param) ? "_fused" : "_separate");
};
INSTANTIATE_TEST_SUITE_P(Shapes, LayerNormLinearTest,
                         ::testing::Combine(::testing::ValuesIn(kLnCases), ::testing::ValuesIn(kLnStrategies),
                                            ::testing::Values(DType::F32, DType::F16, DType::I8), ::testing::Values(true)),
                         ln_case_name);
// fuse-ln=off: the same op as a LayerNorm pass and the GEMM (both tested on their own elsewhere).
INSTANTIATE_TEST_SUITE_P(Separate, LayerNormLinearTest,
                         ::testing::Combine(::testing::Values(LnCase{61, 70, 130}), ::testing::Values(kLnStrategies[0]),
                                            ::testing::Values(DType::F32), ::testing::Values(false)),
                         ln_case_name);

TEST(LayerNormLinearArgs, RefusesStridedX) {
  vk::Context& c = shared_context();
  graph::Graph g(c.device());
  auto x = g.input("x", Shape{4, 8});
  auto w = g.input("w", Shape{3, 8});
  auto gamma = g.input("g", Shape{8}), beta = g.input("b", Shape{8});
  EXPECT_THROW(ops::layer_norm_linear(g, x, {gamma, beta, 1e-5f}, w, {}, {.x_ld = 16}), std::invalid_argument);
  EXPECT_THROW(ops::layer_norm_linear(g, x, {gamma, {}, 1e-5f}, w, {}), std::invalid_argument);
}

}  // namespace
}  // namespace longstream::testing
