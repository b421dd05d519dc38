#pragma once
// The scale head and the relative pose head on the aggregator's last layer.
#include <vector>

#include "engine/model/transformer_block.hpp"

namespace longstream::model {

// Scale: exp(MLP(mean over the call's frames of the scale token of Z_last))) -> [1].
// z: [S * P, 2C]; the scale token is row `token` of each frame.
graph::Tensor build_scale_head(GraphBuilder& b, const graph::Tensor& z, int64_t frames, int64_t tokens_per_frame,
                               int64_t token);

struct PoseHeadPlan {
  int64_t frames = 1;
  // Batch: a [frames x frames] visibility table (params or constant).
  graph::Tensor visible;
  // Streaming: per (iteration, block), where keys / values come from; the visibility
  // table then covers the cache slots plus the current frame.
  std::function<KvSource(int iteration, int block, const graph::Tensor& qkv)> kv_source;
  int64_t visible_cols = 0;
};

// Relative pose head. z: [S * P, 2C]; the camera token is row 0 of each frame.
// Returns the activated encodings [S, 9], translation multiplied by `scale` ([1]).
graph::Tensor build_pose_head(GraphBuilder& b, const graph::Tensor& z, int64_t tokens_per_frame,
                              const graph::Tensor& scale, const PoseHeadPlan& plan);

// Official visibility of the pose-head mask for one call or segment (spec 6.2):
// visible(i, j) = j <= i and (keyframe i ? j >= prevKF(i) : (j == ref_i or ref_j == ref_i)).
std::vector<uint32_t> pose_visibility(const std::vector<int>& is_keyframe, const std::vector<int>& local_ref);

}  // namespace longstream::model
