#pragma once
// The four official inference procedures over a whole (small) sequence, with outputs
// named as in the golden files: full (one batch forward), batch_refresh,
// stream_causal, stream_window. Used by `longstream verify` and the parity tests.
#include <map>
#include <span>
#include <string>
#include <vector>

#include "engine/model/device_weights.hpp"
#include "graph/dtype.hpp"

namespace longstream::stream {

struct ProcedureSettings {
  int64_t keyframe_stride = 8, refresh = 4, window = 48;
  std::vector<int> is_keyframe, keyframe_indices;  // full/: the schedule of the call
  bool dense_outputs = true;
  graph::DType kv_dtype = graph::DType::F32;  // K/V caches of the stream_* procedures
};

// Outputs: rel_pose_enc [S,9], predicted_scale_factor [1] (the last call's),
// abs_pose_enc [S,9], extrinsics_w2c [S,3,4], intrinsics [S,3,3], and with dense
// outputs depth, depth_conf [S,H,W], world_points [S,H,W,3], world_points_conf [S,H,W].
using ProcedureOutputs = std::map<std::string, std::vector<float>>;

ProcedureOutputs run_procedure(vk::Context& ctx, const model::DeviceWeights& weights, const std::string& procedure,
                               std::span<const float> images, int64_t frames, int64_t height, int64_t width,
                               const ProcedureSettings& settings);

const std::vector<std::string>& procedure_names();

}  // namespace longstream::stream
