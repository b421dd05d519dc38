#include "engine/model/aggregator.hpp"

#include <algorithm>
#include <array>

#include "graph/ops/conv.hpp"
#include "graph/ops/copy.hpp"
#include "graph/ops/elementwise.hpp"
#include "graph/ops/image.hpp"
#include "graph/ops/norm.hpp"

namespace longstream::model {

namespace ops = graph::ops;
using graph::Shape;
using graph::Tensor;

namespace {

// Repeats a [rows, C] block at rows [at, at + rows) of every frame of a [S * P, C] tensor.
void broadcast_rows(graph::Graph& g, const Tensor& block, const Tensor& dst, int64_t frames, int64_t per_frame,
                    int64_t at) {
  const int64_t n = block.numel(), C = dst.shape.last();
  ops::copy_block(g, block, 0, dst.rows(at, 1), per_frame * C, frames, n);
}

Tensor patch_embed(GraphBuilder& b, const FrameGeometry& geo, const FrameTables& t, const Tensor& images, int64_t S,
                   Tensor& patch_tokens_out) {
  auto& g = b.graph();
  const auto& cfg = b.config();
  const int64_t Cv = cfg.vit_embed_dim, n = geo.patches, T = geo.vit_tokens, R = cfg.num_register_tokens;
  std::array<float, 3> mean, sd;
  for (int c = 0; c < 3; ++c) {
    mean[size_t(c)] = float(cfg.image_normalization.mean[size_t(c)]);
    sd[size_t(c)] = float(cfg.image_normalization.std[size_t(c)]);
  }
  // Frames stacked vertically: a stride = kernel conv without padding never mixes them.
  Tensor hwc = ops::normalize_image(g, images, mean, sd);
  Tensor patches = ops::conv2d(g, hwc, b.w("aggregator.patch_embed.patch_embed.proj.weight"),
                               b.w("aggregator.patch_embed.patch_embed.proj.bias"), {.stride = cfg.patch_size});
  b.trace("vit_patch_conv_tokens", patches.reshape(Shape{S * n, Cv}));
  Tensor with_pos = ops::add(g, patches.reshape(Shape{S * n, Cv}), t.vit_pos);  // table broadcast per frame
  Tensor x = g.transient(Shape{S * T, Cv});
  broadcast_rows(g, t.vit_specials, x, S, T, 0);
  ops::copy_block(g, with_pos, n * Cv, x.rows(1 + R, 1), T * Cv, S, n * Cv);

  BlockDims d{Cv, cfg.vit_heads, cfg.vit_head_dim, cfg.vit_mlp_hidden, float(cfg.vit_block_norm_eps)};
  AttentionPlan within{.within_frame = true, .tokens_per_frame = T};
  b.trace("vit_tokens_in", x);
  for (int i = 0; i < cfg.vit_depth; ++i) {
    x = transformer_block(b, "aggregator.patch_embed.blocks." + std::to_string(i), d, x, nullptr, within);
    b.trace("vit_block" + std::to_string(i) + "_out", x);
  }

  // Final norm of the patch rows only, written straight into the aggregator tokens.
  patch_tokens_out = g.transient(Shape{S * n, Cv});
  for (int64_t f = 0; f < S; ++f)
    ops::layer_norm(g, x.rows(f * T + 1 + R, n), Cv, b.w("aggregator.patch_embed.norm.weight"),
                    b.w("aggregator.patch_embed.norm.bias"), float(cfg.vit_layer_norm_eps),
                    {.out = patch_tokens_out.rows(f * n, n)});
  return patch_tokens_out;
}

}  // namespace

AggregatorOutput build_aggregator(GraphBuilder& b, const FrameGeometry& geo, const FrameTables& t,
                                  const Tensor& images, const AggregatorPlan& plan) {
  auto& g = b.graph();
  const auto& cfg = b.config();
  const int64_t S = plan.frames, P = geo.tokens, C = cfg.embed_dim, n = geo.patches;
  AggregatorOutput out;
  if (cfg.vit_embed_dim != C) throw std::invalid_argument("ViT width must equal the aggregator width");
  Tensor patch_tokens = patch_embed(b, geo, t, images, S, out.patch_tokens);

  Tensor x = g.transient(Shape{S * P, C});
  broadcast_rows(g, t.specials, x, S, P, 0);
  ops::copy_block(g, patch_tokens, n * C, x.rows(geo.patch_start, 1), P * C, S, n * C);
  out.tokens_in = x;
  b.trace("vit_x_norm_patchtokens", patch_tokens);
  b.trace("aggregator_tokens_in", x);

  BlockDims d{C, cfg.num_heads, cfg.head_dim, cfg.mlp_hidden, float(cfg.aggregator_block_norm_eps), cfg.qk_norm,
              float(cfg.aggregator_qk_norm_eps)};
  AttentionPlan frame_plan{.within_frame = true, .tokens_per_frame = P};
  for (int layer = 0; layer < cfg.depth; ++layer) {
    const std::string l = std::to_string(layer);
    Tensor f = transformer_block(b, "aggregator.frame_blocks." + l, d, x, &t.rope, frame_plan);
    AttentionPlan global_plan{.tokens_per_frame = P, .mask = plan.global_mask, .window = plan.window};
    if (plan.kv_source) {  // streaming: the cache holds exactly what the frame may see
      global_plan.mask = graph::ops::AttentionMask::None;
      global_plan.kv_source = [&, layer](const Tensor& qkv) { return plan.kv_source(layer, qkv); };
    }
    Tensor gl = transformer_block(b, "aggregator.global_blocks." + l, d, f, &t.rope, global_plan);
    if (std::find(plan.keep_layers.begin(), plan.keep_layers.end(), layer) != plan.keep_layers.end()) {
      Tensor z = g.transient(Shape{S * P, 2 * C});
      ops::place_columns(g, f, z, 0);
      ops::place_columns(g, gl, z, C);
      out.layers[layer] = z;
    }
    x = gl;
  }
  return out;
}

}  // namespace longstream::model
