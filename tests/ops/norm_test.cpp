// LayerNorm (affine or not, both epsilons), AdaLN modulation, per-head QK-norm and 2D
// RoPE against the C++ reference.
#include <cmath>
#include <cstdlib>
#include <optional>

#include "graph/ops/linear.hpp"
#include "graph/ops/norm.hpp"
#include "graph/ops/pointwise.hpp"
#include "graph/ops/rope.hpp"
#include "tests/ops/op_harness.hpp"
#include "tests/reference/ops_reference.hpp"

namespace longstream::testing {
namespace {

using graph::Shape;
namespace ops = graph::ops;

struct NormCase {
  int64_t rows, C;
};
// 1-sized edges, sizes below / not multiple of the 64-wide workgroup, model widths.
const NormCase kNormCases[] = {{1, 1}, {1, 7}, {3, 63}, {5, 65}, {17, 128}, {9, 1024}, {4, 2048}};

// Both reduction paths: one subgroup per row, and the shared-memory workgroup.
class LayerNormTest : public DeviceTest, public ::testing::WithParamInterface<std::tuple<NormCase, bool>> {
 protected:
  void SetUp() override {
    DeviceTest::SetUp();
    kernels_.emplace(ctx().device(), std::get<1>(GetParam()) ? "norm=subgroup" : "norm=shared");
  }
  void TearDown() override {
    kernels_.reset();
    DeviceTest::TearDown();
  }
  std::optional<vk::ScopedKernelPolicy> kernels_;
};

TEST_P(LayerNormTest, AffineAndPlainAtBothEpsilons) {
  auto [R, C] = std::get<0>(GetParam());
  auto x = random_values(size_t(R * C), 1, 2.0f);
  for (size_t i = 0; i < x.size(); ++i) x[i] += 0.5f;  // non-zero mean
  auto gamma = random_values(size_t(C), 2), beta = random_values(size_t(C), 3);
  OpRun run(ctx());
  auto tx = run.input(Shape{R, C}, x);
  auto tg = run.constant(Shape{C}, gamma), tb = run.constant(Shape{C}, beta);
  auto out = run.run({ops::layer_norm(run.graph(), tx, C, tg, tb, 1e-6f), ops::layer_norm(run.graph(), tx, C, {}, {}, 1e-5f)});
  // fp32 two-pass statistics: a few ulps of the normalised value (|v| < ~5).
  EXPECT_TENSOR_NEAR(out[0], reference::layer_norm(x, R, C, gamma, beta, 1e-6f), 2e-6, 2e-6, "layer_norm affine");
  EXPECT_TENSOR_NEAR(out[1], reference::layer_norm(x, R, C, {}, {}, 1e-5f), 2e-6, 2e-6, "layer_norm plain");
}

TEST_P(LayerNormTest, AdaLnModulation) {
  auto [R, C] = std::get<0>(GetParam());
  auto g = random_values(size_t(R * C), 4), cond = random_values(size_t(R * C), 5);
  auto w = random_values(size_t(3 * C * C), 6, 1.0f / std::sqrt(float(C))), b = random_values(size_t(3 * C), 7, 0.1f);
  OpRun run(ctx());
  auto tg = run.input(Shape{R, C}, g), tc = run.input(Shape{R, C}, cond);
  auto tw = run.constant(Shape{3 * C, C}, w), tbias = run.constant(Shape{3 * C}, b);
  auto mod = ops::linear(run.graph(), ops::unary(run.graph(), ops::Unary::Silu, tc), tw, tbias);
  auto out = run.run({ops::adaln_modulate(run.graph(), tg, mod, 1e-6f)});
  const double tol = 2e-6 * std::sqrt(double(C)) + 2e-6;
  EXPECT_TENSOR_NEAR(out[0], reference::adaln_modulate(g, cond, w, b, R, C), tol, tol, "adaln");
}

INSTANTIATE_TEST_SUITE_P(Shapes, LayerNormTest, ::testing::Combine(::testing::ValuesIn(kNormCases), ::testing::Bool()),
                         [](const auto& info) {
                           const auto& c = std::get<0>(info.param);
                           return std::to_string(c.rows) + "x" + std::to_string(c.C) +
                                  (std::get<1>(info.param) ? "_subgroup" : "_shared");
                         });

struct HeadCase {
  int64_t tokens, heads, head_dim, period, max_pos;
};
const HeadCase kHeadCases[] = {{1, 1, 4, 1, 0}, {7, 3, 8, 7, 3}, {26, 4, 16, 26, 5}, {52, 2, 32, 26, 5},
                               {413, 16, 64, 413, 37}, {9, 16, 128, 9, 4}};

class QkNormRopeTest : public DeviceTest, public ::testing::WithParamInterface<HeadCase> {};

TEST_P(QkNormRopeTest, NormAndRopeSeparatelyAndFused) {
  auto c = GetParam();
  const int64_t C = c.heads * c.head_dim, T = c.tokens;
  auto qkv = random_values(size_t(T * 3 * C), 8, 1.5f);
  auto qg = random_values(size_t(c.head_dim), 9), qb = random_values(size_t(c.head_dim), 10);
  auto kg = random_values(size_t(c.head_dim), 11), kb = random_values(size_t(c.head_dim), 12);
  // Positions: specials at (0,0) then a grid; repeating every `period` tokens.
  std::vector<int32_t> pos(size_t(c.period * 2), 0);
  for (int64_t t = 0; t < c.period; ++t) {
    pos[size_t(2 * t)] = int32_t(t % (c.max_pos + 1));
    pos[size_t(2 * t + 1)] = int32_t((t * 7) % (c.max_pos + 1));
  }
  const int64_t quarter = c.head_dim / 4;
  std::vector<float> cos_t(size_t((c.max_pos + 1) * quarter)), sin_t(cos_t.size());
  for (int64_t p = 0; p <= c.max_pos; ++p)
    for (int64_t j = 0; j < quarter; ++j) {
      float angle = float(p) * reference::rope_inv_freq(size_t(j), size_t(c.head_dim / 2), 100.0f);
      cos_t[size_t(p * quarter + j)] = float(std::cos(double(angle)));
      sin_t[size_t(p * quarter + j)] = float(std::sin(double(angle)));
    }
  std::vector<uint32_t> pos_u(pos.begin(), pos.end());
  for (int mode = 0; mode < 3; ++mode) {
    bool norm = mode != 1, rope = mode != 0;
    OpRun run(ctx());
    auto t = run.input(Shape{T, 3 * C}, qkv);
    ops::QkNormRopeArgs a;
    a.qkv = t;
    a.tokens = T;
    a.heads = c.heads;
    a.head_dim = c.head_dim;
    a.norm = norm;
    a.q_gamma = run.constant(Shape{c.head_dim}, qg);
    a.q_beta = run.constant(Shape{c.head_dim}, qb);
    a.k_gamma = run.constant(Shape{c.head_dim}, kg);
    a.k_beta = run.constant(Shape{c.head_dim}, kb);
    a.rope = rope;
    a.positions = run.graph().constant_u32("pos", pos_u);
    a.position_period = c.period;
    a.cos_table = run.graph().constant_f32("cos", cos_t);
    a.sin_table = run.graph().constant_f32("sin", sin_t);
    ops::qk_norm_rope(run.graph(), a);
    auto out = run.run({t});
    // Reference: per part (q, k) on [T, H, D] slices; v untouched.
    std::vector<int32_t> py(static_cast<size_t>(T)), px(static_cast<size_t>(T));
    for (int64_t i = 0; i < T; ++i) {
      py[size_t(i)] = pos[size_t(2 * (i % c.period))];
      px[size_t(i)] = pos[size_t(2 * (i % c.period) + 1)];
    }
    std::vector<float> expect = qkv;
    for (int part = 0; part < 2; ++part) {
      std::vector<float> x(size_t(T * C));
      for (int64_t i = 0; i < T; ++i)
        for (int64_t j = 0; j < C; ++j) x[size_t(i * C + j)] = qkv[size_t(i * 3 * C + part * C + j)];
      if (norm) x = reference::head_layer_norm(x, T, c.heads, c.head_dim, part ? kg : qg, part ? kb : qb, 1e-5f);
      if (rope) x = reference::rope2d(x, T, c.heads, c.head_dim, py, px, 100.0f);
      for (int64_t i = 0; i < T; ++i)
        for (int64_t j = 0; j < C; ++j) expect[size_t(i * 3 * C + part * C + j)] = x[size_t(i * C + j)];
    }
    EXPECT_TENSOR_NEAR(out[0], expect, 3e-6, 3e-6, std::string("qk norm ") + (norm ? "on" : "off") + " rope " + (rope ? "on" : "off"));
  }
}

INSTANTIATE_TEST_SUITE_P(Shapes, QkNormRopeTest, ::testing::ValuesIn(kHeadCases), [](const auto& info) {
  const auto& c = info.param;
  return std::to_string(c.tokens) + "t_" + std::to_string(c.heads) + "h_" + std::to_string(c.head_dim) + "d";
});

}  // namespace
}  // namespace longstream::testing
