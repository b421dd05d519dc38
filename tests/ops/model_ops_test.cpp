// Small model-specific kernels: image normalisation (per-channel affine into HWC),
// pose activation (quaternion L2 normalisation, fov ReLU, translation x scale) and the
// KV ring write (anchor / wrapped ring slots chosen per run).
#include <algorithm>
#include <cmath>

#include "graph/ops/image.hpp"
#include "graph/ops/pose_activation.hpp"
#include "graph/ops/ring_write.hpp"
#include "tests/ops/layout.hpp"
#include "tests/ops/op_harness.hpp"
#include "tests/reference/ops_reference.hpp"

namespace longstream::testing {
namespace {

using graph::Shape;
namespace ops = graph::ops;

TEST_F(DeviceTest, NormalizeImageIsThePerChannelAffineInHwc) {
  const std::array<float, 3> mean = {0.485f, 0.456f, 0.406f}, sd = {0.229f, 0.224f, 0.225f};
  for (auto [S, H, W] : {std::array<int64_t, 3>{1, 1, 1}, {2, 14, 28}, {3, 5, 7}}) {
    auto x = random_values(size_t(S * 3 * H * W), 1, 0.3f);
    OpRun run(ctx());
    auto t = run.input(Shape{S, 3, H, W}, x);
    auto out = run.run({ops::normalize_image(run.graph(), t, mean, sd)});
    for (int64_t s = 0; s < S; ++s) {
      std::vector<float> frame(x.begin() + s * 3 * H * W, x.begin() + (s + 1) * 3 * H * W);
      auto ref = reference::channel_normalize(frame, 3, size_t(H * W), mean, sd);
      std::vector<float> got(out[0].begin() + s * 3 * H * W, out[0].begin() + (s + 1) * 3 * H * W);
      EXPECT_EQ(hwc_to_chw(got, 3, H, W), ref);  // the same float32 division
    }
  }
}

TEST_F(DeviceTest, PoseActivationNormalisesQuaternionsAndScalesTranslation) {
  for (int64_t rows : {1, 7, 65}) {
    auto p = random_values(size_t(rows * 9), 2);
    for (int64_t r = 0; r < rows; r += 3) p[size_t(r * 9 + 3)] = p[size_t(r * 9 + 4)] = p[size_t(r * 9 + 5)] = p[size_t(r * 9 + 6)] = 0;
    OpRun run(ctx());
    auto t = run.input(Shape{rows, 9}, p);
    auto s = run.input(Shape{1}, {1.75f});
    auto out = run.run({ops::pose_activation(run.graph(), t, s), ops::pose_activation(run.graph(), t)});
    auto ref = reference::normalize_quaternions(p, size_t(rows), 9);
    for (int64_t r = 0; r < rows; ++r) {
      for (int i = 0; i < 3; ++i) {
        EXPECT_FLOAT_EQ(out[1][size_t(r * 9 + i)], p[size_t(r * 9 + i)]);
        EXPECT_FLOAT_EQ(out[0][size_t(r * 9 + i)], 1.75f * p[size_t(r * 9 + i)]);
      }
      for (int i = 3; i < 7; ++i) EXPECT_NEAR(out[0][size_t(r * 9 + i)], ref[size_t(r * 9 + i)], 2e-7);
      for (int i = 7; i < 9; ++i) EXPECT_EQ(out[0][size_t(r * 9 + i)], std::max(p[size_t(r * 9 + i)], 0.0f));
    }
  }
}

// An f32 ring, and an f16 one (--kv-dtype f16) that holds each value rounded to nearest.
class RingWriteTest : public DeviceTest, public ::testing::WithParamInterface<graph::DType> {};

TEST_P(RingWriteTest, GoesToTheAnchorOrTheWrappedRingTail) {
  const graph::DType dtype = GetParam();
  if (dtype == graph::DType::F16) LONGSTREAM_SKIP_WITHOUT_F16(ctx());
  const int64_t rows = 3, cols = 5, ld = 7, anchor = 3, ring = 7;
  auto src = random_values(size_t(rows * ld), 3);
  src[0] = 65504.0f;               // the largest f16
  src[1] = 1.0f + 1.0f / 4096.0f;  // halfway between two f16s: rounds to even, 1.0
  graph::Graph g(ctx().device());
  auto ts = g.input("src", Shape{rows, ld});
  graph::DeviceTensor ring_tensor(ctx(), Shape{anchor + ring, cols}, dtype, "ring", graph::Int8Layout::Codes);
  ring_tensor.zero(ctx());
  auto slot = g.params("slot", 8);
  ops::ring_write(g, {.src = ts, .rows = rows, .cols = cols, .src_ld = ld, .ring = g.external(ring_tensor),
                      .ring_ld = cols, .anchor_rows = anchor, .ring_rows = ring, .slot = slot});
  graph::CompiledGraph compiled(ctx(), std::move(g));
  compiled.set_input(ts, src);
  const auto stored = dtype == graph::DType::F16 ? round_to_half(src) : src;
  if (dtype == graph::DType::F16) {
    EXPECT_EQ(stored[1], 1.0f);
  }
  std::vector<float> expect(size_t((anchor + ring) * cols), 0.0f);
  for (auto [mode, tail] : {std::pair<uint32_t, uint32_t>{0, 0}, {1, 0}, {1, 5}}) {  // anchor, ring, wrapping
    uint32_t s[2] = {mode, tail};
    compiled.set_params(slot, s, sizeof s);
    compiled.run();
    for (int64_t r = 0; r < rows; ++r) {
      int64_t dst = mode == 0 ? r : anchor + (int64_t(tail) + r) % ring;
      for (int64_t c = 0; c < cols; ++c) expect[size_t(dst * cols + c)] = stored[size_t(r * ld + c)];
    }
  }
  EXPECT_EQ(ring_tensor.download(ctx()), expect);
}

// An int8 ring (--kv-dtype int8): runs of head_dim = 5 columns (odd, so runs straddle
// 4-byte words), each with its scale, against reference::quantize_int8 of the f32 ring;
// an all-zero run gets scale 0 and codes 0, a run's largest magnitude the code +-127.
TEST_F(DeviceTest, RingWriteQuantisesEachHeadOfAnInt8Ring) {
  LONGSTREAM_SKIP_WITHOUT_INT8(ctx());
  const int64_t rows = 3, head_dim = 5, cols = 3 * head_dim, ld = 17, anchor = 3, ring = 4, groups = cols / head_dim;
  auto src = random_values(size_t(rows * ld), 9, 3.0f);
  for (int64_t c = 0; c < head_dim; ++c) src[size_t(ld + head_dim + c)] = 0.0f;  // row 1, head 1: all zero
  graph::Graph g(ctx().device());
  auto ts = g.input("src", Shape{rows, ld});
  graph::DeviceTensor ring_tensor(ctx(), Shape{anchor + ring, cols}, graph::DType::I8, "ring",
                                  graph::Int8Layout::Codes);
  graph::DeviceTensor scales(ctx(), Shape{anchor + ring, groups}, graph::DType::F32, "scales");
  ring_tensor.zero(ctx());
  scales.zero(ctx());
  auto slot = g.params("slot", 8);
  ops::ring_write(g, {.src = ts, .rows = rows, .cols = cols, .src_ld = ld, .ring = g.external(ring_tensor),
                      .ring_ld = cols, .anchor_rows = anchor, .ring_rows = ring, .slot = slot,
                      .scales = g.external(scales), .head_dim = head_dim});
  graph::CompiledGraph compiled(ctx(), std::move(g));
  compiled.set_input(ts, src);
  std::vector<float> expect(size_t((anchor + ring) * cols), 0.0f);
  for (auto [mode, tail] : {std::pair<uint32_t, uint32_t>{0, 0}, {1, 2}}) {  // anchor, a wrapping ring tail
    uint32_t s[2] = {mode, tail};
    compiled.set_params(slot, s, sizeof s);
    compiled.run();
    for (int64_t r = 0; r < rows; ++r) {
      const int64_t dst = mode == 0 ? r : anchor + (int64_t(tail) + r) % ring;
      for (int64_t c = 0; c < cols; ++c) expect[size_t(dst * cols + c)] = src[size_t(r * ld + c)];
    }
  }
  const auto ref = reference::quantize_int8(expect, size_t(anchor + ring), size_t(cols), size_t(head_dim));
  const auto codes = ring_tensor.download(ctx()), got_scales = scales.download(ctx());
  EXPECT_TENSOR_NEAR(got_scales, ref.scales, 0.0, 3e-7, "int8 ring scales");
  EXPECT_EQ(got_scales[size_t(1 * groups + 1)], 0.0f);
  for (size_t i = 0; i < codes.size(); ++i) {
    ASSERT_LE(std::fabs(codes[i] - ref.codes[i]), 1.0f) << "code " << i;
    const float scale = got_scales[i / size_t(head_dim)];
    ASSERT_LE(std::fabs(codes[i] * scale - expect[i]), 0.5f * scale * (1 + 1e-6f)) << "value " << i;
  }
  for (int64_t run = 0; run < (anchor + ring) * groups; ++run) {
    if (got_scales[size_t(run)] == 0.0f) continue;
    float amax = 0.0f;
    for (int64_t c = 0; c < head_dim; ++c) amax = std::max(amax, std::fabs(codes[size_t(run * head_dim + c)]));
    EXPECT_EQ(amax, 127.0f) << "run " << run;
  }
}

INSTANTIATE_TEST_SUITE_P(DTypes, RingWriteTest, ::testing::Values(graph::DType::F32, graph::DType::F16),
                         [](const auto& info) { return std::string(graph::dtype_name(info.param)); });

}  // namespace
}  // namespace longstream::testing
