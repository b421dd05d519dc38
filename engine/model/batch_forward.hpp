#pragma once
// One model call over S frames with no cache (the official batch forward): the
// aggregator's global attention uses a block-causal (or window) frame mask, the scale is
// one value for the call, the pose head sees the call's keyframe schedule. Built and
// recorded once for (S, H, W); images and the schedule change per run.
#include <map>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "engine/model/device_weights.hpp"
#include "engine/model/frame_tables.hpp"
#include "graph/executor.hpp"

namespace longstream::model {

struct BatchForwardOptions {
  graph::ops::AttentionMask mask = graph::ops::AttentionMask::BlockCausal;
  int64_t window = 0;       // Window mask: frames kept besides the anchor
  bool dense_outputs = true;  // depth / points heads
  bool traces = false;        // read back stage outputs of the traced tensors
  bool timestamps = false;
};

class BatchForward {
 public:
  BatchForward(vk::Context& ctx, const DeviceWeights& weights, int64_t frames, int64_t height, int64_t width,
               BatchForwardOptions options = {});

  // images: [S, 3, H, W] in [0, 1]; is_keyframe / local_ref: per frame, refs within the call.
  void run(std::span<const float> images, const std::vector<int>& is_keyframe, const std::vector<int>& local_ref);
  // Outputs: rel_pose_enc [S, 9], scale [1], depth [S, H, W], depth_conf [S, H, W],
  // world_points [S, H, W, 3] (camera frame, x scale), world_points_conf [S, H, W],
  // and with traces on, every traced stage by name.
  std::vector<float> read(const std::string& name) const;
  bool has(const std::string& name) const;
  const FrameGeometry& geometry() const { return geo_; }
  const graph::CompiledGraph& compiled() const { return *compiled_; }

 private:
  FrameGeometry geo_;
  int64_t frames_;
  std::vector<std::unique_ptr<graph::DeviceTensor>> tables_;
  graph::Tensor images_, visible_;
  std::map<std::string, graph::Tensor> outputs_;
  std::unique_ptr<graph::CompiledGraph> compiled_;
};

}  // namespace longstream::model
