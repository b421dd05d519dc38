// Checkpoints of a FrameSession (engine/stream/session_checkpoint.*): a session saved
// after k frames, destroyed, restored and run on gives every output of the frames after
// k bit-identical to a session never interrupted, in streaming causal with refresh,
// streaming window and batch_refresh, with f32 and f16 K/V; and checkpoints of another
// session, model or size, truncated or corrupt, are refused with one CheckpointError.
#include <algorithm>
#include <cstdio>
#include <cstring>
#include <map>
#include <sstream>

#include "engine/stream/session_checkpoint.hpp"
#include "engine/weights/weight_set.hpp"
#include "tests/support/device_fixture.hpp"
#include "tests/support/golden.hpp"

namespace longstream::testing {
namespace {

constexpr int64_t kHeight = 28, kWidth = 42;

const model::DeviceWeights& tiny_weights() {
  static const auto set = weights::WeightSet::bind(golden_file("tiny_weights.safetensors"));
  static const model::DeviceWeights weights(shared_context(), set, graph::DType::F32);
  return weights;
}

std::vector<float> frame_image(int64_t i) {
  auto v = random_values(size_t(3 * kHeight * kWidth), uint32_t(100 + i), 0.25f);
  for (auto& x : v) x = std::clamp(0.5f + x, 0.0f, 1.0f);
  return v;
}

template <typename T>
bool same_bytes(const T& a, const T& b) {
  return sizeof a == sizeof b && std::memcmp(&a, &b, sizeof a) == 0;
}
bool same_bytes(const std::vector<float>& a, const std::vector<float>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0);
}

// Every output field but the timing, byte for byte.
void expect_identical(const stream::StreamFrame& got, const stream::StreamFrame& want, const std::string& where) {
  SCOPED_TRACE(where + ", frame " + std::to_string(want.index));
  EXPECT_EQ(got.index, want.index);
  EXPECT_EQ(got.is_keyframe, want.is_keyframe);
  EXPECT_EQ(got.reference, want.reference);
  EXPECT_TRUE(same_bytes(got.rel_pose_enc, want.rel_pose_enc)) << "rel_pose_enc";
  EXPECT_TRUE(same_bytes(got.abs_pose_enc, want.abs_pose_enc)) << "abs_pose_enc";
  EXPECT_TRUE(same_bytes(got.scale, want.scale)) << "scale";
  EXPECT_TRUE(same_bytes(got.w2c, want.w2c)) << "w2c";
  EXPECT_TRUE(same_bytes(got.intrinsics, want.intrinsics)) << "intrinsics";
  EXPECT_TRUE(same_bytes(got.depth, want.depth)) << "depth";
  EXPECT_TRUE(same_bytes(got.depth_conf, want.depth_conf)) << "depth_conf";
  EXPECT_TRUE(same_bytes(got.points, want.points)) << "points";
  EXPECT_TRUE(same_bytes(got.points_conf, want.points_conf)) << "points_conf";
}

struct Case {
  const char* name;
  stream::SessionOptions options;
  int64_t frames;
  std::vector<int64_t> cuts;  // save after this many frames
};

stream::SessionOptions streaming(stream::AttentionMode attention, graph::DType kv) {
  stream::SessionOptions o;
  o.attention = attention;
  o.keyframe_stride = 2;
  o.refresh = attention == stream::AttentionMode::Causal ? 3 : 0;  // segments of 5 frames
  o.window = 3;
  o.kv_dtype = kv;
  return o;
}

// Runs `c` once without a break, saving a checkpoint at every cut on the way (which must
// not disturb it), then continues each checkpoint in a new session after the first is gone.
void check_resumes_bit_identically(vk::Context& ctx, const Case& c) {
  const auto& weights = tiny_weights();
  std::vector<stream::StreamFrame> reference;
  std::map<int64_t, std::string> saved;
  {
    auto session = stream::make_session(ctx, weights, kHeight, kWidth, c.options);
    for (int64_t i = 0; i < c.frames; ++i) {
      for (auto& f : session->push(frame_image(i))) reference.push_back(std::move(f));
      if (std::count(c.cuts.begin(), c.cuts.end(), i + 1)) {
        std::ostringstream out;
        stream::save_checkpoint(*session, out);
        saved[i + 1] = out.str();
      }
    }
    for (auto& f : session->finish()) reference.push_back(std::move(f));
  }
  ASSERT_EQ(int64_t(reference.size()), c.frames);
  for (const auto& [cut, bytes] : saved) {
    std::istringstream in(bytes);
    auto session = stream::restore_session(ctx, weights, in);
    EXPECT_EQ(session->frames_pushed(), cut);
    std::vector<stream::StreamFrame> rest;
    for (int64_t i = cut; i < c.frames; ++i)
      for (auto& f : session->push(frame_image(i))) rest.push_back(std::move(f));
    for (auto& f : session->finish()) rest.push_back(std::move(f));
    ASSERT_FALSE(rest.empty());
    const size_t first = size_t(rest.front().index);
    ASSERT_EQ(first + rest.size(), reference.size()) << c.name << " resumed after " << cut;
    for (size_t j = 0; j < rest.size(); ++j)
      expect_identical(rest[j], reference[first + j], std::string(c.name) + " resumed after " + std::to_string(cut));
  }
}

class CheckpointTest : public DeviceTest {};

// Segments of 5 frames: refreshes at frames 4 and 8. Cut after 3 (before the first
// refresh), 5 (just after it) and 7 (mid-segment).
TEST_F(CheckpointTest, StreamingCausalWithRefreshResumesBitIdentically) {
  check_resumes_bit_identically(ctx(), {"causal f32", streaming(stream::AttentionMode::Causal, graph::DType::F32), 10, {3, 5, 7}});
}

TEST_F(CheckpointTest, StreamingCausalWithF16KvResumesBitIdentically) {
  LONGSTREAM_SKIP_WITHOUT_F16(ctx());
  check_resumes_bit_identically(ctx(), {"causal f16", streaming(stream::AttentionMode::Causal, graph::DType::F16), 10, {1, 6}});
}

// Window 3: trimmed from frame 3 on, the ring wraps; cuts before and after the wrap.
TEST_F(CheckpointTest, StreamingWindowResumesBitIdentically) {
  check_resumes_bit_identically(ctx(), {"window f32", streaming(stream::AttentionMode::Window, graph::DType::F32), 10, {2, 5, 8}});
}

TEST_F(CheckpointTest, StreamingWindowWithF16KvResumesBitIdentically) {
  LONGSTREAM_SKIP_WITHOUT_F16(ctx());
  check_resumes_bit_identically(ctx(), {"window f16", streaming(stream::AttentionMode::Window, graph::DType::F16), 10, {4, 7}});
}

// Int8 caches: the codes and their per row and head scales are saved and restored, so a
// resumed run is bit-identical too (causal across a refresh; window across the ring's wrap).
TEST_F(CheckpointTest, StreamingWithInt8KvResumesBitIdentically) {
  LONGSTREAM_SKIP_WITHOUT_INT8(ctx());
  check_resumes_bit_identically(ctx(), {"causal int8", streaming(stream::AttentionMode::Causal, graph::DType::I8), 10, {3, 6}});
  check_resumes_bit_identically(ctx(), {"window int8", streaming(stream::AttentionMode::Window, graph::DType::I8), 10, {5}});
}

// Chunks of 5 frames overlapping by one (frames 0-4, 4-8, 8-10): cuts before the first
// chunk, at both chunk boundaries and one frame after.
TEST_F(CheckpointTest, BatchRefreshResumesBitIdentically) {
  stream::SessionOptions o;
  o.mode = stream::SessionMode::BatchRefresh;
  o.keyframe_stride = 2;
  o.refresh = 3;
  check_resumes_bit_identically(ctx(), {"batch_refresh", o, 11, {3, 5, 6, 9}});
}

std::string checkpoint_after(vk::Context& ctx, const stream::SessionOptions& o, int64_t frames) {
  auto session = stream::make_session(ctx, tiny_weights(), kHeight, kWidth, o);
  for (int64_t i = 0; i < frames; ++i) session->push(frame_image(i));
  std::ostringstream out;
  stream::save_checkpoint(*session, out);
  return out.str();
}

// The CheckpointError restoring `bytes` gives (empty when it restores).
std::string restore_error(vk::Context& ctx, const model::DeviceWeights& weights, const std::string& bytes,
                          const std::optional<stream::CheckpointIdentity>& expected = std::nullopt) {
  std::istringstream in(bytes);
  try {
    stream::restore_session(ctx, weights, in, expected);
  } catch (const stream::CheckpointError& e) {
    return e.what();
  }
  return "";
}

// docs/streaming.md's size formula, to the byte for the rings (each ring's rows are an
// array with an 8-byte count), within 8 KiB for the rest (the model configuration's JSON mostly).
TEST_F(CheckpointTest, SizeFollowsTheDocumentedFormula) {
  const auto& cfg = tiny_weights().config();
  const int64_t frames = 3, C = cfg.embed_dim;
  const std::string bytes = checkpoint_after(ctx(), streaming(stream::AttentionMode::Causal, graph::DType::F32), frames);
  const auto file = stream::decode_checkpoint(bytes);
  const int64_t P = model::FrameGeometry::of(cfg, kHeight, kWidth).tokens;
  const int64_t agg = cfg.depth * (8 + frames * P * 2 * C * 4);
  const int64_t pose = cfg.rel_pose_iterations * cfg.rel_pose_trunk_depth * (8 + frames * 2 * (2 * C) * 4);
  EXPECT_EQ(int64_t(file.section("aggregator_rings").size()), agg);
  EXPECT_EQ(int64_t(file.section("pose_rings").size()), pose);
  const int64_t rest = int64_t(bytes.size()) - agg - pose;
  EXPECT_GT(rest, 84 * frames);
  EXPECT_LT(rest, 84 * frames + 8192);
  std::printf("  tiny checkpoint after %lld frames at %lldx%lld (P = %lld): %zu bytes, rings %lld, rest %lld\n",
              (long long)frames, (long long)kHeight, (long long)kWidth, (long long)P, bytes.size(),
              (long long)(agg + pose), (long long)rest);
}

// An int8 checkpoint's rings: per ring the live rows' codes (1 byte each), then their
// scales (4 bytes per row and head of k and of v), each an array with an 8-byte count.
TEST_F(CheckpointTest, Int8KvCheckpointHoldsCodesAndScales) {
  LONGSTREAM_SKIP_WITHOUT_INT8(ctx());
  const auto& cfg = tiny_weights().config();
  const int64_t frames = 3, C = cfg.embed_dim, rings = cfg.rel_pose_iterations * cfg.rel_pose_trunk_depth;
  const auto file =
      stream::decode_checkpoint(checkpoint_after(ctx(), streaming(stream::AttentionMode::Causal, graph::DType::I8), frames));
  const int64_t P = model::FrameGeometry::of(cfg, kHeight, kWidth).tokens;
  const int64_t agg = cfg.depth * (8 + frames * P * 2 * C + 8 + frames * P * 2 * cfg.num_heads * 4);
  const int64_t pose = rings * (8 + frames * 2 * (2 * C) + 8 + frames * 2 * cfg.rel_pose_heads * 4);
  EXPECT_EQ(int64_t(file.section("aggregator_rings").size()), agg);
  EXPECT_EQ(int64_t(file.section("pose_rings").size()), pose);
}

TEST_F(CheckpointTest, OtherOptionsSizeOrModelAreRefusedNamingWhatDiffers) {
  const auto options = streaming(stream::AttentionMode::Window, graph::DType::F32);
  const std::string bytes = checkpoint_after(ctx(), options, 2);
  const stream::CheckpointIdentity same{options, kHeight, kWidth};
  EXPECT_EQ(restore_error(ctx(), tiny_weights(), bytes, same), "");
  auto other = same;
  other.options.window = 4;
  EXPECT_EQ(restore_error(ctx(), tiny_weights(), bytes, other),
            "the checkpoint was written with --window 3, this session has --window 4");
  other = same;
  other.options.kv_dtype = graph::DType::F16;
  EXPECT_NE(restore_error(ctx(), tiny_weights(), bytes, other).find("--kv-dtype f32"), std::string::npos);
  other = same;
  other.options.mode = stream::SessionMode::BatchRefresh;
  EXPECT_NE(restore_error(ctx(), tiny_weights(), bytes, other).find("--mode streaming"), std::string::npos);
  other = same;
  other.width = 56;
  EXPECT_EQ(restore_error(ctx(), tiny_weights(), bytes, other),
            "the checkpoint was written with an input size of 28x42, this session has an input size of 28x56");
  other = same;
  other.options.timestamps = true;  // profiling only
  EXPECT_EQ(restore_error(ctx(), tiny_weights(), bytes, other), "");

  // Same configuration, other weights; then another configuration.
  const model::DeviceWeights random(ctx(), tiny_weights().config(), graph::DType::F32, 7);
  EXPECT_NE(restore_error(ctx(), random, bytes).find("with other weights (fingerprint"), std::string::npos);
  auto config = tiny_weights().config();
  config.keyframe_stride += 1;
  const model::DeviceWeights reconfigured(ctx(), config, graph::DType::F32, 7);
  EXPECT_EQ(restore_error(ctx(), reconfigured, bytes),
            "the checkpoint was written with another model configuration than these weights'");
}

TEST_F(CheckpointTest, TruncatedOrCorruptCheckpointsAreRefused) {
  const std::string bytes = checkpoint_after(ctx(), streaming(stream::AttentionMode::Causal, graph::DType::F32), 2);
  for (size_t cut : {size_t(0), size_t(7), size_t(20), bytes.size() / 2, bytes.size() - 1}) {
    const std::string why = restore_error(ctx(), tiny_weights(), bytes.substr(0, cut));
    EXPECT_TRUE(why.find("truncated") != std::string::npos || why.find("magic") != std::string::npos)
        << cut << ": " << why;
  }
  std::string flipped = bytes;
  flipped[bytes.size() / 2] ^= 0x10;
  EXPECT_NE(restore_error(ctx(), tiny_weights(), flipped).find("CRC-32"), std::string::npos);

  // Well-formed files whose sections do not fit the session.
  auto rewrite = [&](const std::string& section, auto change) {
    auto file = stream::decode_checkpoint(bytes);
    for (auto& [name, data] : file.sections)
      if (name == section) change(data);
    return restore_error(ctx(), tiny_weights(), stream::encode_checkpoint(file));
  };
  EXPECT_EQ(rewrite("aggregator_rings", [](std::string& d) { d.pop_back(); }),
            "checkpoint section 'aggregator_rings' is truncated");
  EXPECT_EQ(rewrite("pose_rings", [](std::string& d) { d += "x"; }), "checkpoint section 'pose_rings' has 1 unread bytes");
  // The aggregator anchor length (after two counters) beyond the anchor region.
  EXPECT_NE(rewrite("stream", [](std::string& d) { d[16] = char(0x7f); }).find("does not fit"), std::string::npos);
  EXPECT_EQ(rewrite("session", [](std::string& d) { d[0] = 9; }), "checkpoint section 'session' holds an unknown setting");
  auto file = stream::decode_checkpoint(bytes);
  file.sections.erase(std::remove_if(file.sections.begin(), file.sections.end(),
                                     [](const auto& s) { return s.first == "pose_chain"; }),
                      file.sections.end());
  EXPECT_EQ(restore_error(ctx(), tiny_weights(), stream::encode_checkpoint(file)), "checkpoint has no section 'pose_chain'");
}

}  // namespace
}  // namespace longstream::testing
