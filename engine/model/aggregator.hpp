#pragma once
// DINOv2 patch embedding and the alternating frame / global aggregator.
#include <functional>
#include <map>
#include <vector>

#include "engine/model/frame_tables.hpp"

namespace longstream::model {

struct AggregatorPlan {
  int64_t frames = 1;
  // Batch global attention over the call's frames (ignored when kv_source is set).
  graph::ops::AttentionMask global_mask = graph::ops::AttentionMask::BlockCausal;
  int64_t window = 0;
  // Streaming: per global layer, where keys and values come from (see AttentionPlan).
  std::function<KvSource(int layer, const graph::Tensor& qkv)> kv_source;
  std::vector<int> keep_layers;  // layers whose Z = [frame | global] output is kept
};

struct AggregatorOutput {
  graph::Tensor patch_tokens;                // [S * n, Cv] ViT final-norm patch tokens
  graph::Tensor tokens_in;                   // [S * P, C] tokens entering layer 0
  std::map<int, graph::Tensor> layers;       // kept layer -> Z [S * P, 2C]
};

AggregatorOutput build_aggregator(GraphBuilder& b, const FrameGeometry& geo, const FrameTables& tables,
                                  const graph::Tensor& images, const AggregatorPlan& plan);

}  // namespace longstream::model
