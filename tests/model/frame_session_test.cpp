// The session interface both procedures share: what push/finish return when, the
// queries the bench reads, and one validation of the settings.
#include <stdexcept>

#include "engine/stream/frame_session.hpp"
#include "engine/weights/weight_set.hpp"
#include "tests/support/device_fixture.hpp"
#include "tests/support/golden.hpp"

namespace longstream::testing {
namespace {

TEST_F(DeviceTest, BatchSessionReturnsWholeChunksAndTheRestOnFinish) {
  auto set = weights::WeightSet::bind(golden_file("tiny_weights.safetensors"));
  model::DeviceWeights weights(ctx(), set, graph::DType::F32);
  stream::SessionOptions o;
  o.mode = stream::SessionMode::BatchRefresh;
  o.keyframe_stride = 2;
  o.refresh = 2;  // chunks of 3 frames overlapping by one
  o.dense_outputs = false;
  auto session = stream::make_session(ctx(), weights, 28, 42, o);
  EXPECT_EQ(session->frame_graph(), nullptr);
  EXPECT_EQ(session->last_graph(), nullptr);
  std::vector<float> image(size_t(3 * 28 * 42), 0.5f);
  std::vector<size_t> returned;
  for (int i = 0; i < 4; ++i) returned.push_back(session->push(image).size());
  EXPECT_EQ(returned, (std::vector<size_t>{0, 0, 3, 0}));
  EXPECT_NE(session->last_graph(), nullptr);
  auto rest = session->finish();
  ASSERT_EQ(rest.size(), 1u);
  EXPECT_EQ(rest[0].index, 3);
  EXPECT_EQ(session->frames_pushed(), 4);
  EXPECT_EQ(session->cached_tokens(), 0);
}

TEST_F(DeviceTest, StreamingSessionReturnsEveryFrameAtOnce) {
  auto set = weights::WeightSet::bind(golden_file("tiny_weights.safetensors"));
  model::DeviceWeights weights(ctx(), set, graph::DType::F32);
  stream::SessionOptions o;
  o.dense_outputs = false;
  auto session = stream::make_session(ctx(), weights, 28, 42, o);
  ASSERT_NE(session->frame_graph(), nullptr);
  EXPECT_EQ(session->last_graph(), session->frame_graph());
  EXPECT_GT(session->device_bytes(), session->frame_graph()->activation_bytes());
  std::vector<float> image(size_t(3 * 28 * 42), 0.5f);
  for (int i = 0; i < 2; ++i) {
    auto frames = session->push(image);
    ASSERT_EQ(frames.size(), 1u);
    EXPECT_EQ(frames[0].index, i);
  }
  EXPECT_TRUE(session->finish().empty());
  EXPECT_EQ(session->cached_tokens(), 2 * session->geometry().tokens);
  o.refresh = 1;
  EXPECT_THROW(stream::make_session(ctx(), weights, 28, 42, o), std::invalid_argument);
}

TEST(SessionSettings, InvalidOnesAreNamedByTheirOption) {
  stream::SessionOptions o;
  EXPECT_EQ(stream::invalid_setting(o), "");
  struct Case {
    void (*change)(stream::SessionOptions&);
    const char* option;
  } cases[] = {
      {[](stream::SessionOptions& s) { s.keyframe_stride = 0; }, "--keyframe-stride"},
      {[](stream::SessionOptions& s) { s.refresh = 1; }, "--refresh"},
      {[](stream::SessionOptions& s) { s.refresh = -1; }, "--refresh"},
      {[](stream::SessionOptions& s) { s.max_cache_frames = -1; }, "--max-cache-frames"},
      {[](stream::SessionOptions& s) {
         s.attention = stream::AttentionMode::Window;
         s.window = 1;
       },
       "--window"},
      {[](stream::SessionOptions& s) {
         s.mode = stream::SessionMode::BatchRefresh;
         s.refresh = 0;
       },
       "--refresh"},
  };
  for (const auto& c : cases) {
    stream::SessionOptions bad;
    c.change(bad);
    EXPECT_NE(stream::invalid_setting(bad).find(c.option), std::string::npos) << c.option << ": " << stream::invalid_setting(bad);
  }
}

}  // namespace
}  // namespace longstream::testing
