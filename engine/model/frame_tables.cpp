#include "engine/model/frame_tables.hpp"

#include <algorithm>
#include <stdexcept>

#include "engine/tables/pos_embed_resize.hpp"
#include "engine/tables/rope_tables.hpp"

namespace longstream::model {

FrameGeometry FrameGeometry::of(const weights::ModelConfig& cfg, int64_t height, int64_t width) {
  FrameGeometry g;
  const int64_t ps = cfg.patch_size;
  if (height <= 0 || width <= 0 || height % ps || width % ps)
    throw std::invalid_argument("input size " + std::to_string(height) + "x" + std::to_string(width) +
                                " (HxW) is not a positive multiple of the patch size " + std::to_string(ps));
  g.height = height;
  g.width = width;
  g.patch_h = height / ps;
  g.patch_w = width / ps;
  g.patches = g.patch_h * g.patch_w;
  g.vit_tokens = 1 + cfg.num_register_tokens + g.patches;
  g.patch_start = cfg.patch_start_idx();
  g.tokens = g.patch_start + g.patches;
  return g;
}

FrameTables make_frame_tables(GraphBuilder& b, const FrameGeometry& geo) {
  const auto& cfg = b.config();
  const auto& W = b.weights();
  const int64_t Cv = cfg.vit_embed_dim, C = cfg.embed_dim, R = cfg.num_register_tokens;
  FrameTables t;

  // ViT: cls + pos[0] (a float32 add, as PyTorch), then the registers (no position).
  const auto& pos = W.host("aggregator.patch_embed.pos_embed");
  auto resized = tables::interpolate_pos_embed(pos, size_t(cfg.pos_embed_grid), size_t(Cv), size_t(geo.patch_h),
                                               size_t(geo.patch_w));
  const auto& cls = W.host("aggregator.patch_embed.cls_token");
  const auto& regs = W.host("aggregator.patch_embed.register_tokens");
  std::vector<float> vit_specials(size_t((1 + R) * Cv));
  for (int64_t c = 0; c < Cv; ++c) vit_specials[size_t(c)] = cls[size_t(c)] + resized[size_t(c)];
  std::copy(regs.begin(), regs.end(), vit_specials.begin() + Cv);
  t.vit_specials = b.table("vit_specials", graph::Shape{1 + R, Cv}, vit_specials);
  t.vit_pos = b.table("vit_pos", graph::Shape{geo.patches, Cv},
                      std::vector<float>(resized.begin() + Cv, resized.end()));

  // Aggregator specials: camera token, registers, scale token (same for every frame).
  std::vector<float> specials;
  const auto& cam = W.host("aggregator.camera_token_norm");
  const auto& reg = W.host("aggregator.register_token_norm");
  specials.insert(specials.end(), cam.begin(), cam.end());
  specials.insert(specials.end(), reg.begin(), reg.end());
  if (cfg.enable_scale_token) {
    const auto& scale = W.host("scale_token");
    specials.insert(specials.end(), scale.begin(), scale.end());
  }
  if (int64_t(specials.size()) != geo.patch_start * C) throw std::logic_error("special tokens do not match patch_start");
  t.specials = b.table("specials", graph::Shape{geo.patch_start, C}, specials);

  // RoPE: positions of one frame and cos/sin for positions 0 .. max(h, w).
  auto positions = tables::rope_positions(size_t(geo.patch_h), size_t(geo.patch_w), size_t(geo.patch_start));
  t.rope.positions = b.graph().constant_u32("rope_pos", std::vector<uint32_t>(positions.begin(), positions.end()));
  auto rt = tables::rope_tables(size_t(std::max(geo.patch_h, geo.patch_w)), size_t(cfg.head_dim), float(cfg.rope_freq));
  t.rope.cos_table = b.table("rope_cos", graph::Shape{int64_t(rt.cos.size())}, rt.cos);
  t.rope.sin_table = b.table("rope_sin", graph::Shape{int64_t(rt.sin.size())}, rt.sin);
  t.rope.period = geo.tokens;
  return t;
}

}  // namespace longstream::model
