#pragma once
// Depth and point DPT heads on the kept aggregator layers, activated and scaled.
#include "engine/model/aggregator.hpp"

namespace longstream::model {

struct DenseOutputs {
  graph::Tensor depth, depth_conf;    // [S, H, W]
  graph::Tensor points, points_conf;  // [S, H, W, 3] camera frame, [S, H, W]
};

DenseOutputs build_dense_heads(GraphBuilder& b, const FrameGeometry& geo, const AggregatorOutput& agg, int64_t frames,
                               const graph::Tensor& scale, bool trace = false);

}  // namespace longstream::model
