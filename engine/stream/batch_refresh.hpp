#pragma once
// The official `batch_refresh` protocol as a stream: overlapping chunks of
// (refresh - 1) * stride + 1 frames through the batch forward (block-causal mask, one
// scale per chunk). Chunk b > 0 starts at the last frame of chunk b - 1, forced to be a
// keyframe referencing itself, and its first frame's outputs are dropped. Frames are
// buffered one chunk at a time, never the whole sequence.
#include <map>
#include <memory>
#include <span>
#include <vector>

#include "engine/model/batch_forward.hpp"
#include "engine/stream/frame_session.hpp"

namespace longstream::stream {

class BatchRefreshSession final : public FrameSession {
 public:
  BatchRefreshSession(vk::Context& ctx, const model::DeviceWeights& weights, int64_t height, int64_t width,
                      const SessionOptions& options);

  // Buffers the frame; returns the frames whose outputs became final (a whole chunk at once).
  std::vector<StreamFrame> push(std::span<const float> image) override;
  // Processes the last, possibly shorter chunk.
  std::vector<StreamFrame> finish() override;
  int64_t chunk_frames() const { return chunk_; }
  // The recordings' activations (one per chunk length run so far).
  uint64_t device_bytes() const override;
  // The recording of the last chunk run (its timings, for profiling); null before any.
  const graph::CompiledGraph* last_graph() const override { return last_ ? &last_->compiled() : nullptr; }

 protected:
  void write_state(CheckpointFile& file) const override;  // definitions in session_checkpoint.cpp
  void read_state(const CheckpointFile& file) override;

 private:
  std::vector<StreamFrame> run_chunk();
  model::BatchForward& forward_for(int64_t frames);

  int64_t chunk_ = 0;
  int64_t start_ = 0;       // global index of the buffered chunk's first frame
  int64_t chunks_done_ = 0;
  std::vector<float> buffer_;  // buffered frames [n, 3, H, W]
  std::map<int64_t, std::unique_ptr<model::BatchForward>> forwards_;
  const model::BatchForward* last_ = nullptr;
};

}  // namespace longstream::stream
