// Sessions of the public API on the tiny golden sequence: every value equals, bit for bit,
// the engine's own procedure on the same device (the same code runs), and the official
// outputs within the golden tolerance.
#include <cstring>

#include "engine/pose/camera.hpp"
#include "engine/pose/unproject.hpp"
#include "engine/stream/procedures.hpp"
#include "engine/weights/weight_set.hpp"
#include "tests/api/api_fixture.hpp"
#include "tests/support/compare.hpp"

namespace longstream::testing {
namespace {

struct Case {
  const char* procedure;
  Mode mode;
  Attention attention;
};

class ApiSessionGolden : public DeviceTest, public ::testing::WithParamInterface<Case> {};

// Every frame of the golden sequence through push_tensor, in push order.
std::vector<FrameResult> run_api(const Case& c, const weights::ModelConfig& mc, bool dense) {
  const auto& io = golden_file("tiny_io.safetensors");
  const auto images = io.to_f32("images");
  const auto& shape = io.tensor("images").shape;  // [S, 3, H, W]
  const int H = int(shape[2]), W = int(shape[3]);
  Session session(golden_model(), {.mode = c.mode,
                                   .attention = c.attention,
                                   .window = int(mc.window_size),
                                   .keyframe_stride = int(mc.keyframe_stride),
                                   .refresh = int(mc.refresh),
                                   .dense_outputs = dense});
  std::vector<FrameResult> out;
  const size_t frame = size_t(3) * H * W;
  for (int64_t i = 0; i < shape[0]; ++i) {
    auto got = session.push_tensor(images.data() + size_t(i) * frame, H, W);
    if (c.mode == Mode::Streaming) {
      EXPECT_EQ(got.size(), 1u) << "frame " << i;
    }
    for (auto& f : got) out.push_back(std::move(f));
    EXPECT_EQ(session.frames_pushed(), i + 1);
  }
  for (auto& f : session.finish()) out.push_back(std::move(f));
  EXPECT_EQ(session.height(), H);
  EXPECT_EQ(session.width(), W);
  EXPECT_GT(session.device_bytes(), 0u);
  return out;
}

std::vector<float> slice(const std::vector<float>& v, size_t i, size_t n) {
  return {v.begin() + std::ptrdiff_t(i * n), v.begin() + std::ptrdiff_t((i + 1) * n)};
}

TEST_P(ApiSessionGolden, EqualsTheEngineAndMatchesGolden) {
  const Case c = GetParam();
  const auto& io = golden_file("tiny_io.safetensors");
  auto set = weights::WeightSet::bind(golden_file("tiny_weights.safetensors"));
  model::DeviceWeights weights(ctx(), set, graph::DType::F32);
  const auto& mc = weights.config();
  const auto& shape = io.tensor("images").shape;
  const int64_t S = shape[0], H = shape[2], W = shape[3];
  stream::ProcedureSettings s;
  s.keyframe_stride = mc.keyframe_stride;
  s.refresh = mc.refresh;
  s.window = mc.window_size;
  const auto engine = stream::run_procedure(ctx(), weights, c.procedure, io.to_f32("images"), S, H, W, s);

  const auto frames = run_api(c, mc, true);
  ASSERT_EQ(int64_t(frames.size()), S);
  const size_t n = size_t(H * W);
  for (int64_t i = 0; i < S; ++i) {
    SCOPED_TRACE("frame " + std::to_string(i));
    const FrameResult& f = frames[size_t(i)];
    ASSERT_EQ(f.index, i);
    ASSERT_EQ(f.height, H);
    ASSERT_EQ(f.width, W);
    const auto w2c = slice(engine.at("extrinsics_w2c"), size_t(i), 12);
    for (int r = 0; r < 3; ++r)
      for (int k = 0; k < 4; ++k) EXPECT_EQ(f.world_to_camera[4 * r + k], double(w2c[4 * r + k]));
    EXPECT_EQ(f.world_to_camera[12], 0);
    EXPECT_EQ(f.world_to_camera[15], 1);
    // camera_to_world is the float64 inverse, as the CLI's trajectory files.
    const auto camera = pose::CameraW2C::from_3x4(w2c.data());
    const auto c2w = pose::camera_to_world(camera);
    for (int r = 0; r < 3; ++r) {
      for (int k = 0; k < 3; ++k) EXPECT_EQ(f.camera_to_world[4 * r + k], c2w.R[3 * r + k]);
      EXPECT_EQ(f.camera_to_world[4 * r + 3], c2w.position[r]);
    }
    const auto K = slice(engine.at("intrinsics"), size_t(i), 9);
    for (int k = 0; k < 9; ++k) EXPECT_EQ(f.intrinsics[k], double(K[k]));
    EXPECT_EQ(f.depth, slice(engine.at("depth"), size_t(i), n));
    EXPECT_EQ(f.depth_confidence, slice(engine.at("depth_conf"), size_t(i), n));
    EXPECT_EQ(f.points, pose::camera_points_to_world(slice(engine.at("world_points"), size_t(i), 3 * n), camera));
    EXPECT_EQ(f.points_confidence, slice(engine.at("world_points_conf"), size_t(i), n));
    EXPECT_TRUE(f.rgb.empty());  // a tensor push
    pose::Intrinsics intr{K[0], K[4], K[2], K[5]};
    EXPECT_EQ(depth_points(f), pose::unproject_depth_to_world(f.depth, int(H), int(W), intr, camera));
  }
  EXPECT_EQ(frames.back().scale, double(engine.at("predicted_scale_factor")[0]));

  // The official outputs, as the model tests hold the engine to them.
  std::vector<float> w2c, depth;
  for (const auto& f : frames) {
    for (int r = 0; r < 3; ++r)
      for (int k = 0; k < 4; ++k) w2c.push_back(float(f.world_to_camera[4 * r + k]));
    depth.insert(depth.end(), f.depth.begin(), f.depth.end());
  }
  const std::string p = c.procedure;
  auto cmp = compare(w2c, io.to_f32(p + "/extrinsics_w2c"));
  EXPECT_TRUE(cmp.ok()) << cmp.describe(p + "/extrinsics_w2c");
  cmp = compare(depth, io.to_f32(p + "/depth"));
  EXPECT_TRUE(cmp.ok()) << cmp.describe(p + "/depth");

  // Poses only: the same poses, no dense values (window attention differs from causal
  // only in the caches, which the causal case covers).
  if (c.attention == Attention::Window) return;
  const auto poses = run_api(c, mc, false);
  ASSERT_EQ(poses.size(), frames.size());
  for (size_t i = 0; i < poses.size(); ++i) {
    EXPECT_EQ(poses[i].camera_to_world, frames[i].camera_to_world) << i;
    EXPECT_EQ(poses[i].intrinsics, frames[i].intrinsics) << i;
    EXPECT_EQ(poses[i].is_keyframe, frames[i].is_keyframe) << i;
    EXPECT_TRUE(poses[i].depth.empty() && poses[i].depth_confidence.empty() && poses[i].points.empty() &&
                poses[i].points_confidence.empty() && poses[i].rgb.empty());
  }
  EXPECT_THROW(depth_points(poses[0]), InvalidArgument);
}

INSTANTIATE_TEST_SUITE_P(Procedures, ApiSessionGolden,
                         ::testing::Values(Case{"stream_causal", Mode::Streaming, Attention::Causal},
                                           Case{"stream_window", Mode::Streaming, Attention::Window},
                                           Case{"batch_refresh", Mode::BatchRefresh, Attention::Causal}),
                         [](const auto& info) { return std::string(info.param.procedure); });

}  // namespace
}  // namespace longstream::testing
