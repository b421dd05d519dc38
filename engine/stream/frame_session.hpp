#pragma once
// One interface for running a sequence frame by frame, whichever official procedure does
// the work: streaming_refresh (StreamSession: K/V caches, one frame per call) or
// batch_refresh (BatchRefreshSession: overlapping chunks through the batch forward).
// Callers push frames, take the frames whose outputs became final, and finish once.
//
//   auto session = stream::make_session(ctx, weights, H, W, options);
//   for each image: for (auto& f : session->push(image)) use(f);
//   for (auto& f : session->finish()) use(f);
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "engine/model/device_weights.hpp"
#include "engine/model/frame_tables.hpp"
#include "engine/pose/camera.hpp"
#include "engine/pose/keyframe_schedule.hpp"
#include "engine/pose/pose_chain.hpp"
#include "graph/executor.hpp"

namespace longstream::stream {

struct CheckpointFile;
class SessionCheckpoint;

enum class SessionMode { Streaming, BatchRefresh };  // official streaming_refresh / batch_refresh
enum class AttentionMode { Causal, Window };

struct SessionOptions {
  SessionMode mode = SessionMode::Streaming;
  AttentionMode attention = AttentionMode::Causal;
  int64_t window = 48;          // inference window W (frames), window attention
  int64_t keyframe_stride = 8;
  int64_t refresh = 4;          // keyframes per segment including both ends; 0 = never refresh (streaming)
  int64_t max_cache_frames = 0; // streaming causal without refresh: cache capacity (frames); 0 = 64
  graph::DType kv_dtype = graph::DType::F32;  // streaming K/V caches; f16 halves their memory
  bool dense_outputs = true;    // depth and point maps (read back every frame)
  bool timestamps = false;
};

// Why `options` cannot make a session (the first bad setting, named by its command-line
// option), or empty. Sessions throw std::invalid_argument with it; the CLI makes it a
// usage error before any device work.
std::string invalid_setting(const SessionOptions& options);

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

class FrameSession {
 public:
  virtual ~FrameSession() = default;
  FrameSession(const FrameSession&) = delete;
  FrameSession& operator=(const FrameSession&) = delete;

  // Adds the next frame ([3, H, W] in [0, 1]); returns the frames whose outputs became
  // final, in order (streaming: this frame; batch: none, or a whole chunk).
  virtual std::vector<StreamFrame> push(std::span<const float> image) = 0;
  // After the last frame: the frames still pending (batch: the last, shorter chunk).
  virtual std::vector<StreamFrame> finish() = 0;

  int64_t frames_pushed() const { return pushed_; }
  // Makes the next frame pushed a keyframe, whatever the fixed schedule says (a live
  // source's reconnect after a long gap, docs/streaming.md "Gaps in a live stream"); the
  // frames after it reference it. Streaming: it counts towards the next refresh like any
  // keyframe. Batch: it is a keyframe inside its chunk; the chunks stay where they were.
  void force_next_keyframe() { schedule_.force_keyframe(pushed_); }
  // Fixed stride plus the forced keyframes (what a checkpoint saves).
  const pose::KeyframeSchedule& schedule() const { return schedule_; }
  const model::FrameGeometry& geometry() const { return geo_; }
  const SessionOptions& options() const { return options_; }
  // Device memory the session holds: caches and its recordings' activations.
  virtual uint64_t device_bytes() const = 0;
  // Of them, the K/V caches (with an int8 cache's scales); 0 for sessions without rings.
  virtual uint64_t kv_cache_bytes() const { return 0; }
  // Aggregator cache occupancy in tokens (0 without caches).
  virtual int64_t cached_tokens() const { return 0; }
  // The one recording every frame replays, fixed at session start (its memory plan);
  // null where recordings depend on the chunk length (batch).
  virtual const graph::CompiledGraph* frame_graph() const { return nullptr; }
  // The recording whose timings describe the last push's frames; null before any.
  virtual const graph::CompiledGraph* last_graph() const = 0;

 protected:
  // Throws std::invalid_argument with invalid_setting(options).
  FrameSession(vk::Context& ctx, const model::DeviceWeights& weights, int64_t height, int64_t width,
               const SessionOptions& options);
  // Fills abs_pose_enc, w2c and intrinsics from rel_pose_enc along the keyframe chain
  // (frames in index order).
  void compose_pose(StreamFrame& frame);

  // Checkpoints (engine/stream/session_checkpoint.*): each kind adds its sections after
  // the base's (counters, schedule, pose chain); read_state runs on a fresh session made
  // with the checkpoint's options and throws CheckpointError for state it cannot hold.
  friend class SessionCheckpoint;
  virtual void write_state(CheckpointFile& file) const;
  virtual void read_state(const CheckpointFile& file);

  vk::Context& ctx_;
  const model::DeviceWeights& weights_;
  SessionOptions options_;
  model::FrameGeometry geo_;
  pose::KeyframeSchedule schedule_;
  pose::PoseChain chain_;
  int64_t pushed_ = 0;
};

// The session `options.mode` names.
std::unique_ptr<FrameSession> make_session(vk::Context& ctx, const model::DeviceWeights& weights, int64_t height,
                                           int64_t width, const SessionOptions& options);

}  // namespace longstream::stream
