#pragma once
// Streaming inference, one frame per call (the official `streaming_refresh`):
// per aggregator global layer a K/V ring in device memory, 16 pose-head rings (one per
// iteration and trunk block), keyframes every `keyframe_stride` frames, a refresh every
// `refresh - 1` keyframes (caches cleared, the keyframe re-fed without recording its
// outputs), and in window mode the official token-granular trimming after each call.
// The frame's work is recorded once; cache occupancy reaches the kernels through
// per-run key tables, so the recording is replayed for every frame.
#include <array>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "engine/model/device_weights.hpp"
#include "engine/model/frame_tables.hpp"
#include "engine/pose/camera.hpp"
#include "engine/pose/keyframe_schedule.hpp"
#include "engine/pose/pose_chain.hpp"
#include "engine/stream/kv_ring.hpp"
#include "graph/executor.hpp"

namespace longstream::stream {

enum class AttentionMode { Causal, Window };

struct StreamOptions {
  AttentionMode mode = AttentionMode::Causal;
  int64_t window = 48;          // inference window W (frames), window mode
  int64_t keyframe_stride = 8;
  int64_t refresh = 4;          // keyframes per segment including both ends; 0 = never refresh
  int64_t max_cache_frames = 0; // causal without refresh: cache capacity (frames); 0 = 64
  graph::DType kv_dtype = graph::DType::F32;  // K/V caches; f16 halves their memory
  bool dense_outputs = true;    // depth and point maps (read back every frame)
  bool timestamps = false;
};

struct StreamFrame {
  int64_t index = 0;
  pose::PoseEncoding rel_pose_enc{};  // relative to the reference keyframe (translation x scale)
  pose::PoseEncoding abs_pose_enc{};  // composed along the keyframe chain
  float scale = 0;
  pose::CameraW2C w2c;
  pose::Intrinsics intrinsics;
  bool is_keyframe = false;
  int64_t reference = 0;              // global reference frame
  std::vector<float> depth, depth_conf;           // [H, W]
  std::vector<float> points, points_conf;         // [H, W, 3] camera frame (x scale), [H, W]
  double gpu_ms = 0;                  // device time of the recorded call(s), when timed
};

class StreamSession {
 public:
  StreamSession(vk::Context& ctx, const model::DeviceWeights& weights, int64_t height, int64_t width,
                StreamOptions options);
  ~StreamSession();

  // Feeds the next frame ([3, H, W] in [0, 1]) and returns its outputs.
  StreamFrame feed(std::span<const float> image);
  int64_t frames_fed() const { return next_; }
  const model::FrameGeometry& geometry() const { return geo_; }
  // Device memory held by the session (rings + both recordings' activations).
  uint64_t device_bytes() const;
  // Aggregator cache occupancy in tokens (for tests and progress).
  int64_t cached_tokens() const { return agg_ring_.tokens(); }
  const graph::CompiledGraph& frame_graph() const;

 private:
  struct Recording;
  void run_call(Recording& rec, std::span<const float> image, bool keyframe, int64_t local_ref);
  void clear_caches();
  void after_call();

  vk::Context& ctx_;
  const model::DeviceWeights& weights_;
  StreamOptions options_;
  model::FrameGeometry geo_;
  pose::KeyframeSchedule schedule_;
  pose::PoseChain chain_;
  std::vector<std::unique_ptr<graph::DeviceTensor>> agg_rings_, pose_rings_;
  KvRingState agg_ring_, pose_ring_;
  std::vector<std::pair<int, int>> segment_;  // (keyframe, local ref) per cached pose slot frame
  std::unique_ptr<Recording> record_, seed_;
  int64_t next_ = 0, segment_start_ = 0, keyframes_seen_ = 0;
};

}  // namespace longstream::stream
