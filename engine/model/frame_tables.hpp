#pragma once
// Per-resolution constants: the interpolated ViT position table, the special-token
// blocks, RoPE positions and cos/sin tables. Computed on the host once per input size.
#include <vector>

#include "engine/model/graph_builder.hpp"
#include "engine/model/transformer_block.hpp"

namespace longstream::model {

struct FrameGeometry {
  int64_t height = 0, width = 0;    // model input (multiples of the patch size)
  int64_t patch_h = 0, patch_w = 0, patches = 0;
  int64_t vit_tokens = 0;           // cls + registers + patches
  int64_t tokens = 0;               // aggregator tokens per frame (P)
  int64_t patch_start = 0;          // first patch token of an aggregator frame
  static FrameGeometry of(const weights::ModelConfig& cfg, int64_t height, int64_t width);
};

struct FrameTables {
  graph::Tensor vit_specials;   // [1 + registers, Cv]: cls + pos[0], register tokens
  graph::Tensor vit_pos;        // [patches, Cv]: interpolated position table
  graph::Tensor specials;       // [patch_start, C]: camera, registers, scale token
  RopeInputs rope;              // aggregator RoPE
};

// Adds the tables to the builder (device constants owned by it).
FrameTables make_frame_tables(GraphBuilder& b, const FrameGeometry& geo);

}  // namespace longstream::model
