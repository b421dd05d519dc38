// Pointwise activations (strided views), scale-by-device-scalar, mean over rows.
#include <cmath>

#include "graph/ops/pointwise.hpp"
#include "tests/ops/op_harness.hpp"
#include "tests/reference/ops_reference.hpp"

namespace longstream::testing {
namespace {

using graph::Shape;
namespace ops = graph::ops;

TEST_F(DeviceTest, ActivationsMatchReference) {
  for (int64_t n : {1, 7, 257, 4099}) {
    auto x = random_values(size_t(n), 1, 2.0f);
    OpRun run(ctx());
    auto t = run.input(Shape{n}, x);
    auto out = run.run({ops::unary(run.graph(), ops::Unary::Silu, t), ops::unary(run.graph(), ops::Unary::Relu, t),
                        ops::unary(run.graph(), ops::Unary::Gelu, t), ops::unary(run.graph(), ops::Unary::Exp, t),
                        ops::unary(run.graph(), ops::Unary::InvLog, t), ops::unary(run.graph(), ops::Unary::ExpP1, t)});
    // exp-based: a few ulps; erf approximation |err| <= 1.5e-7 (activations.glsl).
    EXPECT_TENSOR_NEAR(out[0], reference::silu(x), 1e-6, 1e-6, "silu");
    EXPECT_TENSOR_NEAR(out[1], reference::relu(x), 0, 0, "relu");
    EXPECT_TENSOR_NEAR(out[2], reference::gelu_erf(x), 1e-6, 1e-6, "gelu");
    EXPECT_TENSOR_NEAR(out[3], reference::exp_act(x), 1e-7, 1e-6, "exp");
    EXPECT_TENSOR_NEAR(out[4], reference::inv_log(x), 1e-7, 1e-6, "inv_log");
    EXPECT_TENSOR_NEAR(out[5], reference::expp1(x), 1e-7, 1e-6, "expp1");
  }
}

TEST_F(DeviceTest, StridedActivationAndScaleByDeviceScalar) {
  const int64_t R = 5, C = 4;
  auto x = random_values(size_t(R * C), 2);
  OpRun run(ctx());
  auto t = run.input(Shape{R, C}, x);
  auto s = run.input(Shape{1}, {2.5f});
  // exp of column 0..2 of each row, in a new [R, 3] tensor; then scale it by s.
  auto e = ops::unary(run.graph(), ops::Unary::Exp, t, {.rows = R, .cols = 3, .x_ld = C});
  auto scaled = ops::unary(run.graph(), ops::Unary::ScaleBy, e, {.scalar = s});
  auto out = run.run({e, scaled});
  for (int64_t r = 0; r < R; ++r)
    for (int64_t c = 0; c < 3; ++c) {
      float ex = std::exp(x[size_t(r * C + c)]);
      EXPECT_NEAR(out[0][size_t(r * 3 + c)], ex, 1e-6 * ex);
      EXPECT_NEAR(out[1][size_t(r * 3 + c)], 2.5f * ex, 3e-6 * ex);
    }
}

TEST_F(DeviceTest, MeanOverFramesOfStridedRows) {
  for (int64_t frames : {1, 3, 25}) {
    const int64_t C = 130, ld = 3 * C;
    auto x = random_values(size_t(frames * ld), 3);
    OpRun run(ctx());
    auto t = run.input(Shape{frames, ld}, x);
    auto out = run.run({ops::mean_rows(run.graph(), t.rows(0, frames), frames, C, ld)});
    std::vector<float> picked;
    for (int64_t f = 0; f < frames; ++f) picked.insert(picked.end(), x.begin() + f * ld, x.begin() + f * ld + C);
    EXPECT_TENSOR_NEAR(out[0], reference::mean_over_frames(picked, size_t(frames), size_t(C)), 1e-6, 1e-6, "mean");
  }
}

}  // namespace
}  // namespace longstream::testing
