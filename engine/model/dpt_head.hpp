#pragma once
// The DPT dense heads (spec §7, §8): four aggregator taps -> LayerNorm, 1x1 projection + UV
// position embedding, resampling to four scales, fusion (residual conv units, bilinear
// align_corners upsampling), output convolutions at full resolution, activation and the
// metric scale. Every frame is independent: the LayerNorm, the projections and the last
// 1x1 conv run over all frames at once (row-wise ops), the spatial convs per frame.
#include <map>
#include <string>
#include <vector>

#include "engine/model/aggregator.hpp"
#include "engine/model/graph_builder.hpp"

namespace longstream::model {

struct DptInput {
  // One per config dpt_layers entry: aggregator output Z_l, [frames * P, 2C] rows,
  // frame-major, P tokens per frame, the patches from row patch_start of each frame.
  std::vector<graph::Tensor> taps;
  int64_t frames = 1, tokens_per_frame = 0, patch_start = 0;
  int64_t patch_h = 0, patch_w = 0;  // patch grid (row-major patch order)
  int64_t image_h = 0, image_w = 0;  // model input size = output size
  graph::Tensor scale;               // [1] metric scale of the non-confidence outputs; invalid for 1
  // Keep every stage as its own tensor and register frame 0's stages (trace_frame0 and
  // GraphBuilder::trace as "<head>/<stage>"). Off, the PE add after the projection (one
  // frame) and the skip add of the fusion blocks are fused into GEMM epilogues, so some
  // stages never exist on their own.
  bool trace = false;
};

struct DptOutput {
  graph::Tensor values;                // [frames, H, W, output_dim - 1]: activation, x scale
  graph::Tensor conf;                  // [frames, H, W]: confidence activation
  graph::Tensor preactivation_frame0;  // [H, W, output_dim]
  graph::Tensor preactivation;         // [frames * H, W, output_dim]
  // With DptInput::trace: frame 0's stage outputs, HWC [h', w', C], keyed like the golden
  // trace (project0_out, resize0_in, resize0_out, ..., layer1_rn_out, ..., refinenet4_out,
  // ..., refinenet1_out, output_conv1_out, output_conv2_in).
  std::map<std::string, graph::Tensor> trace_frame0;
};

// UV position-embedding tables of one input geometry; both heads can share them (pass the
// same object to both calls; it is filled by the first).
struct DptPosTables {
  int64_t tokens_per_frame = 0, patch_start = 0, patch_h = 0, patch_w = 0, image_h = 0, image_w = 0;
  std::vector<graph::Tensor> taps;  // per tap: [P, oc_k], ratio * PE on the patch rows, 0 elsewhere
  graph::Tensor full;               // [H * W, features / 2]: ratio * PE at full resolution
};

// head: "depth_head" or "point_head". Throws std::invalid_argument on inputs that do not
// match the configuration.
DptOutput build_dpt_head(GraphBuilder& b, const std::string& head, const DptInput& in,
                         DptPosTables* shared_tables = nullptr);

// The head input of a model call from the aggregator's kept layers (all of dpt_layers).
DptInput dpt_input(const weights::ModelConfig& cfg, const FrameGeometry& geo, const AggregatorOutput& agg,
                   int64_t frames, const graph::Tensor& scale);

}  // namespace longstream::model
