// Constant memory over a long stream: 2,000 frames of the tiny model in window mode with
// refresh; device memory never grows after frame 50, host memory stays flat, the cache
// occupancy stays bounded, and the outputs stay finite.
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <span>
#include <fstream>

#include "engine/stream/frame_session.hpp"
#include "engine/weights/weight_set.hpp"
#include "tests/support/device_fixture.hpp"
#include "tests/support/golden.hpp"

namespace longstream::testing {
namespace {

uint64_t resident_bytes() {
  std::ifstream statm("/proc/self/statm");
  uint64_t size = 0, resident = 0;
  statm >> size >> resident;
  return resident * uint64_t(sysconf(_SC_PAGESIZE));
}

TEST_F(DeviceTest, TwoThousandFramesInWindowModeWithRefreshKeepMemoryFlat) {
  auto set = weights::WeightSet::bind(golden_file("tiny_weights.safetensors"));
  model::DeviceWeights weights(ctx(), set, graph::DType::F32);
  stream::SessionOptions o;
  o.attention = stream::AttentionMode::Window;
  o.window = 5;
  o.keyframe_stride = 4;
  o.refresh = 3;
  o.dense_outputs = false;
  const int64_t H = 28, W = 42;  // small frames: the test is about memory, not compute
  auto session = stream::make_session(ctx(), weights, H, W, o);
  std::vector<float> image(size_t(3 * H * W));
  uint64_t device_at_50 = 0, host_at_50 = 0;
  int64_t max_tokens = 0;
  for (int64_t s = 0; s < 2000; ++s) {
    for (size_t i = 0; i < image.size(); ++i) image[i] = 0.5f + 0.4f * std::sin(0.01f * float(i) + 0.05f * float(s));
    auto frames = session->push(image);
    ASSERT_EQ(frames.size(), 1u) << "frame " << s;
    const auto& f = frames[0];
    ASSERT_TRUE(std::isfinite(f.rel_pose_enc[0]) && std::isfinite(f.scale)) << "frame " << s;
    max_tokens = std::max(max_tokens, session->cached_tokens());
    const uint64_t device = ctx().device_memory().stats().reserved_bytes + ctx().upload_memory().stats().reserved_bytes +
                            ctx().readback_memory().stats().reserved_bytes;
    if (s == 50) {
      device_at_50 = device;
      host_at_50 = resident_bytes();
    } else if (s > 50) {
      ASSERT_EQ(device, device_at_50) << "device memory grew at frame " << s;
    }
  }
  const int64_t P = session->geometry().tokens;
  EXPECT_LE(max_tokens, (o.window + 1) * P);  // window trimming bounds the cache
  EXPECT_LT(resident_bytes(), host_at_50 + (8u << 20)) << "host memory grew by more than 8 MiB";
}

// --kv-dtype f16 halves the K/V rings (the activations do not change).
TEST_F(DeviceTest, F16KvCachesTakeHalfTheRingMemory) {
  LONGSTREAM_SKIP_WITHOUT_F16(ctx());
  auto set = weights::WeightSet::bind(golden_file("tiny_weights.safetensors"));
  model::DeviceWeights weights(ctx(), set, graph::DType::F32);
  stream::SessionOptions o;
  o.attention = stream::AttentionMode::Window;
  o.dense_outputs = false;
  auto f32 = stream::make_session(ctx(), weights, 28, 42, o);
  o.kv_dtype = graph::DType::F16;
  auto f16 = stream::make_session(ctx(), weights, 28, 42, o);
  // Window mode, refresh 4, stride 8: 1 anchor frame + 24 ring frames per layer.
  const auto& cfg = weights.config();
  const uint64_t P = uint64_t(f32->geometry().tokens), C = uint64_t(cfg.embed_dim), frames = 25;
  const uint64_t f16_rings = 2 * (uint64_t(cfg.depth) * frames * P * 2 * C +
                                  uint64_t(cfg.rel_pose_iterations * cfg.rel_pose_trunk_depth) * frames * 2 * 2 * C);
  EXPECT_EQ(f32->device_bytes() - f16->device_bytes(), f16_rings);
}

// --kv-dtype int8 quarters the K/V rings and adds their scales: 4 bytes per row and head
// of k and of v (kv_cache_bytes reports the rings with their scales).
TEST_F(DeviceTest, Int8KvCachesTakeAQuarterOfTheRingMemoryPlusTheirScales) {
  LONGSTREAM_SKIP_WITHOUT_INT8(ctx());
  auto set = weights::WeightSet::bind(golden_file("tiny_weights.safetensors"));
  model::DeviceWeights weights(ctx(), set, graph::DType::F32);
  stream::SessionOptions o;
  o.attention = stream::AttentionMode::Window;
  o.dense_outputs = false;
  auto f32 = stream::make_session(ctx(), weights, 28, 42, o);
  o.kv_dtype = graph::DType::I8;
  auto int8 = stream::make_session(ctx(), weights, 28, 42, o);
  const auto& cfg = weights.config();
  const uint64_t P = uint64_t(f32->geometry().tokens), C = uint64_t(cfg.embed_dim), frames = 25;
  const uint64_t agg_rows = uint64_t(cfg.depth) * frames * P, pose_rows = uint64_t(cfg.rel_pose_iterations * cfg.rel_pose_trunk_depth) * frames;
  const uint64_t codes = agg_rows * 2 * C + pose_rows * 2 * 2 * C;
  const uint64_t scales = 4 * (agg_rows * 2 * uint64_t(cfg.num_heads) + pose_rows * 2 * uint64_t(cfg.rel_pose_heads));
  EXPECT_EQ(f32->kv_cache_bytes(), 4 * codes);
  EXPECT_EQ(int8->kv_cache_bytes(), codes + scales);
  EXPECT_EQ(f32->device_bytes() - int8->device_bytes(), 4 * codes - (codes + scales));
}

// A stream long enough to trim (window 3) and refresh (every 2 keyframes of stride 2) many
// times, with int8 caches: each frame's outputs stay within 2e-2 of the f32 session's
// largest (the golden procedures' bound, Int8KvProcedureTest), the cache stays bounded and
// device memory flat.
TEST_F(DeviceTest, Int8KvStreamTrimsAndRefreshesLikeF32) {
  LONGSTREAM_SKIP_WITHOUT_INT8(ctx());
  auto set = weights::WeightSet::bind(golden_file("tiny_weights.safetensors"));
  model::DeviceWeights weights(ctx(), set, graph::DType::F32);
  stream::SessionOptions o;
  o.attention = stream::AttentionMode::Window;
  o.window = 3;
  o.keyframe_stride = 2;
  o.refresh = 3;
  o.dense_outputs = true;
  const int64_t H = 28, W = 42, frames = 40;
  auto f32 = stream::make_session(ctx(), weights, H, W, o);
  o.kv_dtype = graph::DType::I8;
  auto int8 = stream::make_session(ctx(), weights, H, W, o);
  std::vector<float> image(size_t(3 * H * W));
  uint64_t device_at_10 = 0;
  double worst = 0;
  for (int64_t s = 0; s < frames; ++s) {
    for (size_t i = 0; i < image.size(); ++i) image[i] = 0.5f + 0.4f * std::sin(0.013f * float(i) + 0.21f * float(s));
    auto a = f32->push(image), b = int8->push(image);
    ASSERT_EQ(a.size(), 1u);
    ASSERT_EQ(b.size(), 1u);
    EXPECT_EQ(f32->cached_tokens(), int8->cached_tokens()) << "frame " << s;  // the same trimming and refresh
    auto worst_of = [&](std::span<const float> x, std::span<const float> ref) {
      ASSERT_EQ(x.size(), ref.size());
      double max_ref = 0, max_err = 0;
      for (size_t i = 0; i < ref.size(); ++i) {
        max_ref = std::max(max_ref, double(std::fabs(ref[i])));
        max_err = std::max(max_err, std::fabs(double(x[i]) - ref[i]));
      }
      worst = std::max(worst, max_err / max_ref);
    };
    worst_of(b[0].rel_pose_enc, a[0].rel_pose_enc);
    worst_of(b[0].depth, a[0].depth);
    worst_of(b[0].points, a[0].points);
    const uint64_t device = ctx().device_memory().stats().reserved_bytes;
    if (s == 10) device_at_10 = device;
    if (s > 10) {
      ASSERT_EQ(device, device_at_10) << "device memory grew at frame " << s;
    }
  }
  std::printf("  int8 vs f32 K/V over %lld frames: worst max abs / max|f32| %.3g\n", (long long)frames, worst);
  EXPECT_LT(worst, 2e-2);
  EXPECT_GT(worst, 0.0);  // the caches really are int8
}

}  // namespace
}  // namespace longstream::testing

namespace longstream::testing {
namespace {

// Causal mode without refresh grows up to the capacity fixed at session start, then stops
// with a clear message.
TEST_F(DeviceTest, CausalWithoutRefreshStopsWhenTheCacheIsFull) {
  auto set = weights::WeightSet::bind(golden_file("tiny_weights.safetensors"));
  model::DeviceWeights weights(ctx(), set, graph::DType::F32);
  stream::SessionOptions o;
  o.refresh = 0;
  o.max_cache_frames = 3;
  o.keyframe_stride = 4;
  o.dense_outputs = false;
  auto session = stream::make_session(ctx(), weights, 28, 42, o);
  std::vector<float> image(size_t(3 * 28 * 42), 0.5f);
  for (int i = 0; i < 3; ++i) EXPECT_NO_THROW(session->push(image));
  try {
    session->push(image);
    FAIL() << "expected the cache to be full";
  } catch (const std::length_error& e) {
    EXPECT_NE(std::string(e.what()).find("KV cache full"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace longstream::testing
