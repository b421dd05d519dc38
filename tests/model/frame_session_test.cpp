// The session interface both procedures share: what push/finish return when, the
// queries the bench reads, and one validation of the settings.
#include <cmath>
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

// A context of its own (its pipeline library empty, so its workers have every key to make):
// sessions made and dropped before their first frame, the refresh graph's background
// creation included, then the context itself; the fixture fails on any validation message.
TEST_F(DeviceTest, SessionsDroppedBeforeTheirFirstFrameAreClean) {
  vk::DeviceOptions options;
  options.validation = test_validation();
  auto fresh = std::make_unique<vk::Context>(options);
  auto set = weights::WeightSet::bind(golden_file("tiny_weights.safetensors"));
  {
    model::DeviceWeights weights(*fresh, set, graph::DType::F32);
    stream::SessionOptions o;
    o.dense_outputs = false;
    for (auto mode : {stream::SessionMode::Streaming, stream::SessionMode::BatchRefresh}) {
      o.mode = mode;
      stream::make_session(*fresh, weights, 28, 42, o).reset();
    }
    EXPECT_GT(fresh->pipelines().size(), 0u);
  }
  fresh.reset();
}

// force_next_keyframe (a live source's reconnect after a long gap) in both procedures: the
// frame is a keyframe, the frames after it reference it, the schedule records it, and its
// poses differ from the unforced run's only from that frame on.
TEST_F(DeviceTest, AForcedKeyframeIsReferencedInBothProcedures) {
  auto set = weights::WeightSet::bind(golden_file("tiny_weights.safetensors"));
  model::DeviceWeights weights(ctx(), set, graph::DType::F32);
  for (auto mode : {stream::SessionMode::Streaming, stream::SessionMode::BatchRefresh}) {
    stream::SessionOptions o;
    o.mode = mode;
    o.keyframe_stride = 4;
    o.refresh = 2;  // streaming: a refresh at every keyframe; batch: chunks of 5 frames
    o.dense_outputs = false;
    auto run = [&](bool force) {
      auto session = stream::make_session(ctx(), weights, 28, 42, o);
      std::vector<stream::StreamFrame> frames;
      for (int i = 0; i < 7; ++i) {
        std::vector<float> image(size_t(3 * 28 * 42), 0.1f + 0.1f * float(i));
        if (force && i == 2) session->force_next_keyframe();
        for (auto& f : session->push(image)) frames.push_back(std::move(f));
      }
      for (auto& f : session->finish()) frames.push_back(std::move(f));
      EXPECT_EQ(session->schedule().forced(), force ? std::vector<int64_t>{2} : std::vector<int64_t>{});
      return frames;
    };
    const auto fixed = run(false), forced = run(true);
    ASSERT_EQ(forced.size(), 7u);
    ASSERT_EQ(fixed.size(), 7u);
    std::vector<int64_t> refs;
    std::vector<bool> keyframes;
    for (const auto& f : forced) {
      refs.push_back(f.reference);
      keyframes.push_back(f.is_keyframe);
    }
    EXPECT_EQ(keyframes, (std::vector<bool>{true, false, true, false, true, false, false}));
    EXPECT_EQ(refs, (std::vector<int64_t>{0, 0, 0, 2, 2, 4, 4}));
    for (size_t i = 0; i < 2; ++i) EXPECT_EQ(forced[i].rel_pose_enc, fixed[i].rel_pose_enc) << "frame " << i;
    EXPECT_NE(forced[3].rel_pose_enc, fixed[3].rel_pose_enc);  // referenced to frame 2, not 0
    for (const auto& f : forced)
      for (float v : f.abs_pose_enc) EXPECT_TRUE(std::isfinite(v));
  }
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
