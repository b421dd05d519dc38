#pragma once
// Streaming inference, one frame per call (the official `streaming_refresh`):
// per aggregator global layer a K/V ring in device memory, 16 pose-head rings (one per
// iteration and trunk block), keyframes every `keyframe_stride` frames, a refresh every
// `refresh - 1` keyframes (caches cleared, the keyframe re-fed without recording its
// outputs), and in window mode the official token-granular trimming after each call.
// The frame's work is recorded once; cache occupancy reaches the kernels through
// per-run key tables, so the recording is replayed for every frame.
#include <memory>
#include <span>
#include <utility>
#include <vector>

#include "engine/stream/frame_session.hpp"
#include "engine/stream/kv_ring.hpp"

namespace longstream::stream {

class StreamSession final : public FrameSession {
 public:
  StreamSession(vk::Context& ctx, const model::DeviceWeights& weights, int64_t height, int64_t width,
                const SessionOptions& options);
  ~StreamSession() override;

  // Runs the frame and returns its outputs (always exactly one frame).
  std::vector<StreamFrame> push(std::span<const float> image) override;
  std::vector<StreamFrame> finish() override { return {}; }
  // Rings + both recordings' activations.
  uint64_t device_bytes() const override;
  uint64_t kv_cache_bytes() const override;
  int64_t cached_tokens() const override { return agg_ring_.tokens(); }
  const graph::CompiledGraph* frame_graph() const override;
  // The frame recording (a refresh's re-feed of the keyframe is not in its timings).
  const graph::CompiledGraph* last_graph() const override { return frame_graph(); }

 protected:
  void write_state(CheckpointFile& file) const override;  // definitions in session_checkpoint.cpp
  void read_state(const CheckpointFile& file) override;

 private:
  struct Recording;
  void run_call(Recording& rec, std::span<const float> image, bool keyframe, int64_t local_ref);
  void clear_caches();
  void after_call();

  std::vector<std::unique_ptr<graph::DeviceTensor>> agg_rings_, pose_rings_;
  // Int8 caches only: each ring's f32 scales [rows, 2 * heads] (model::KvSource::scales).
  std::vector<std::unique_ptr<graph::DeviceTensor>> agg_scales_, pose_scales_;
  KvRingState agg_ring_, pose_ring_;
  std::vector<std::pair<int, int>> segment_;  // (keyframe, local ref) per cached pose slot frame
  std::unique_ptr<Recording> record_, seed_;
  int64_t segment_start_ = 0, keyframes_seen_ = 0;
};

}  // namespace longstream::stream
