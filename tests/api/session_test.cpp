// push_rgb against the CLI's preprocessing, the chunking of batch sessions, and the errors
// of bad options, bad frames and misuse.
#include <cmath>
#include <cstring>
#include <optional>

#include "engine/preprocess/model_input_rgb8.hpp"
#include "engine/preprocess/official_loader.hpp"
#include "tests/api/api_fixture.hpp"
#include "tests/host/preprocess_golden_cases.hpp"

namespace longstream::testing {
namespace {

using ApiSession = DeviceTest;

// A smooth RGB8 test image, width x height, rows `stride` bytes apart.
std::vector<uint8_t> test_image(int width, int height, size_t stride, int seed) {
  std::vector<uint8_t> px(stride * size_t(height), 0xEE);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x)
      for (int c = 0; c < 3; ++c) px[size_t(y) * stride + 3 * size_t(x) + c] = uint8_t((x * (c + 1) + y * 3 + seed * 40) % 256);
  return px;
}

TEST_F(ApiSession, PushRgbPreprocessesAsTheOfficialLoader) {
  // The golden long-side image of kitti_like (518x157): the loader snaps it to 518x154,
  // and its float output is stored; push_rgb must give exactly that model input (the
  // same poses, bit for bit; poses only, as the dense heads at 518x154 are slow on lavapipe).
  const preprocess::RgbImage long_side = golden_rgb("kitti_like/resized_long_side_u8");
  const auto golden_chw = golden_file(kPreprocessGolden).to_f32("kitti_like/image");
  Session by_rgb(golden_model(), {.dense_outputs = false}), by_tensor(golden_model(), {.dense_outputs = false});
  const auto a = by_rgb.push_rgb(long_side.pixels.data(), long_side.width, long_side.height);
  EXPECT_EQ(by_rgb.height(), 154);
  EXPECT_EQ(by_rgb.width(), 518);
  const auto b = by_tensor.push_tensor(golden_chw.data(), 154, 518);
  ASSERT_EQ(a.size(), 1u);
  ASSERT_EQ(b.size(), 1u);
  EXPECT_EQ(a[0].camera_to_world, b[0].camera_to_world);
  EXPECT_EQ(a[0].intrinsics, b[0].intrinsics);
  EXPECT_EQ(a[0].scale, b[0].scale);
}

TEST_F(ApiSession, PushRgbReadsStridedRowsAndShrinksAsTheCli) {
  // 200x150 shrinks (LANCZOS) to 140x105, then snaps to 140x98: the CLI's steps are
  // official_resize, then to_model_input_chw.
  const int w = 200, h = 150;
  const auto tight = test_image(w, h, size_t(w) * 3, 1);
  const auto padded = test_image(w, h, size_t(w) * 3 + 7, 1);
  preprocess::RgbImage img(w, h);
  img.pixels = tight;
  const auto final_rgb = preprocess::official_resize(img, 140);
  const auto chw = preprocess::to_model_input_chw(final_rgb);
  Session s1(golden_model(), {.long_side = 140}), s2(golden_model(), {.long_side = 140}),
      s3(golden_model(), {.long_side = 140});
  const auto a = s1.push_rgb(tight.data(), w, h);
  const auto b = s2.push_rgb(padded.data(), w, h, w * 3 + 7);
  const auto c = s3.push_tensor(chw.data(), final_rgb.height, final_rgb.width);
  ASSERT_EQ(a.size(), 1u);
  EXPECT_EQ(a[0].height, final_rgb.height);
  EXPECT_EQ(a[0].width, final_rgb.width);
  EXPECT_EQ(a[0].rgb, preprocess::rgb8_from_model_input(chw, final_rgb.height, final_rgb.width));
  EXPECT_EQ(a[0].rgb, b[0].rgb);
  EXPECT_EQ(a[0].world_to_camera, b[0].world_to_camera);
  EXPECT_EQ(a[0].world_to_camera, c[0].world_to_camera);
  EXPECT_EQ(a[0].depth, c[0].depth);
}

TEST_F(ApiSession, BatchSessionsReturnChunksAndTheRestOnFinish) {
  Session s(golden_model(), {.mode = Mode::BatchRefresh, .keyframe_stride = 2, .refresh = 2, .dense_outputs = false});
  const std::vector<float> image(size_t(3 * 28 * 42), 0.5f);
  std::vector<size_t> returned;
  std::vector<int64_t> indices;
  for (int i = 0; i < 4; ++i) {
    auto got = s.push_tensor(image.data(), 28, 42);
    returned.push_back(got.size());
    for (const auto& f : got) indices.push_back(f.index);
  }
  EXPECT_EQ(returned, (std::vector<size_t>{0, 0, 3, 0}));
  for (const auto& f : s.finish()) indices.push_back(f.index);
  EXPECT_EQ(indices, (std::vector<int64_t>{0, 1, 2, 3}));
}

TEST_F(ApiSession, BadOptionsNameTheSetting) {
  struct Bad {
    SessionOptions options;
    const char* says;
  } cases[] = {
      {{.keyframe_stride = 0}, "keyframe-stride"},
      {{.refresh = 1}, "refresh"},
      {{.refresh = -2}, "refresh"},
      {{.attention = Attention::Window, .window = 1}, "window"},
      {{.max_cache_frames = -1}, "max-cache-frames"},
      {{.mode = Mode::BatchRefresh, .refresh = 0}, "refresh"},
      {{.long_side = 13}, "long_side"},
  };
  for (const auto& c : cases) {
    const std::string m = message_of<InvalidArgument>([&] { Session(golden_model(), c.options); });
    EXPECT_EQ(m.rfind("session: ", 0), 0u) << m;
    EXPECT_NE(m.find(c.says), std::string::npos) << m;
  }
}

TEST_F(ApiSession, BadFramesAreInvalidArgumentsAndLeaveTheSessionUsable) {
  Session s(golden_model(), {.dense_outputs = false, .long_side = 70});
  const std::vector<float> tensor(size_t(3 * 28 * 42), 0.5f);
  EXPECT_NE(message_of<InvalidArgument>([&] { s.push_tensor(tensor.data(), 27, 42); }).find("27x42"), std::string::npos);
  EXPECT_THROW(s.push_tensor(nullptr, 28, 42), InvalidArgument);
  std::vector<float> nan = tensor;
  nan[100] = std::nanf("");
  EXPECT_NE(message_of<InvalidArgument>([&] { s.push_tensor(nan.data(), 28, 42); }).find("value 100"), std::string::npos);
  std::vector<float> big = tensor;
  big[5] = 1.5f;
  EXPECT_THROW(s.push_tensor(big.data(), 28, 42), InvalidArgument);
  const auto rgb = test_image(70, 42, 210, 0);  // 70x42 -> 70x42 (multiples of 14)
  EXPECT_THROW(s.push_rgb(rgb.data(), 0, 42), InvalidArgument);
  EXPECT_THROW(s.push_rgb(rgb.data(), 70, 42, 100), InvalidArgument);  // stride < width * 3
  EXPECT_THROW(s.push_rgb(nullptr, 70, 42), InvalidArgument);
  // Too small to give one 14-pixel patch: the preprocessing's message.
  const std::string tiny = message_of<InvalidArgument>([&] { s.push_rgb(rgb.data(), 70, 2); });
  EXPECT_EQ(tiny.rfind("session: push_rgb: ", 0), 0u) << tiny;
  EXPECT_EQ(s.frames_pushed(), 0);
  ASSERT_EQ(s.push_rgb(rgb.data(), 70, 42).size(), 1u);
  EXPECT_EQ(s.height(), 42);
  EXPECT_EQ(s.width(), 70);
  // Another size after the first frame: named, and the session goes on.
  const std::string other = message_of<InvalidArgument>([&] { s.push_tensor(tensor.data(), 28, 42); });
  EXPECT_NE(other.find("28x42"), std::string::npos) << other;
  EXPECT_NE(other.find("42x70"), std::string::npos) << other;
  ASSERT_EQ(s.push_rgb(rgb.data(), 70, 42).size(), 1u);
  EXPECT_EQ(s.frames_pushed(), 2);
}

TEST_F(ApiSession, PushAfterFinishAndMovedFromSessionsAreErrors) {
  Session s(golden_model(), {.dense_outputs = false});
  const std::vector<float> tensor(size_t(3 * 28 * 42), 0.25f);
  ASSERT_EQ(s.push_tensor(tensor.data(), 28, 42).size(), 1u);
  EXPECT_TRUE(s.finish().empty());
  EXPECT_NE(message_of<Error>([&] { s.push_tensor(tensor.data(), 28, 42); }).find("after finish"), std::string::npos);
  EXPECT_THROW(s.finish(), Error);
  Session a(golden_model());
  Session b = std::move(a);
  EXPECT_NE(message_of<Error>([&] { a.push_tensor(tensor.data(), 28, 42); }).find("moved"), std::string::npos);
  EXPECT_EQ(b.push_tensor(tensor.data(), 28, 42).size(), 1u);
  EXPECT_EQ(b.frames_pushed(), 1);
  EXPECT_EQ(a.frames_pushed(), 0);
  // The session keeps its model and device alive.
  std::optional<Session> kept;
  {
    Model m = Model::load(api_device(), {.random_config = "tiny"});
    kept.emplace(m, SessionOptions{.dense_outputs = false});
  }
  EXPECT_EQ(kept->push_tensor(tensor.data(), 28, 42).size(), 1u);
}

}  // namespace
}  // namespace longstream::testing
