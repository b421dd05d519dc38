// The state-dict layout of the official modules (DINOv2 ViT, STreamAggregator, DPTHead,
// RelPoseHead, scale head), derived from the config alone. Checked against
// ../shared/golden/official_keys.txt (released) and tiny_weights.safetensors (tiny).
#include "engine/weights/weight_manifest.hpp"

#include <cmath>

namespace longstream::weights {

namespace {

class ManifestBuilder {
 public:
  std::vector<WeightSpec> specs;

  void add(const std::string& name, std::vector<int64_t> shape, WeightKind kind, bool used = true) {
    const bool matrix = kind == WeightKind::Linear || kind == WeightKind::Conv || kind == WeightKind::ConvTranspose;
    specs.push_back({kWeightPrefix + name, std::move(shape), kind, used, matrix});
  }
  // A matrix int8 weights leave in f32 (an embedding or a head's last layer).
  void keep_f32(const std::string& p) {
    for (auto& s : specs)
      if (s.name == kWeightPrefix + p + ".weight") s.int8 = false;
  }
  void token(const std::string& name, std::vector<int64_t> shape, bool used = true) {
    add(name, std::move(shape), WeightKind::Token, used);
  }
  void linear(const std::string& p, int64_t out, int64_t in) {
    add(p + ".weight", {out, in}, WeightKind::Linear);
    add(p + ".bias", {out}, WeightKind::Bias);
  }
  void layer_norm(const std::string& p, int64_t dim) {
    add(p + ".weight", {dim}, WeightKind::LayerNormWeight);
    add(p + ".bias", {dim}, WeightKind::LayerNormBias);
  }
  void conv(const std::string& p, int64_t out, int64_t in, int64_t k, bool bias = true) {
    add(p + ".weight", {out, in, k, k}, WeightKind::Conv);
    if (bias) add(p + ".bias", {out}, WeightKind::Bias);
  }
  void conv_transpose(const std::string& p, int64_t in, int64_t out, int64_t k) {
    add(p + ".weight", {in, out, k, k}, WeightKind::ConvTranspose);
    add(p + ".bias", {out}, WeightKind::Bias);
  }

  // Pre-norm transformer block; `qk_norm_dim` > 0 adds the per-head q/k LayerNorms.
  void block(const std::string& p, int64_t dim, int64_t hidden, int64_t qk_norm_dim) {
    layer_norm(p + ".norm1", dim);
    linear(p + ".attn.qkv", 3 * dim, dim);
    if (qk_norm_dim > 0) {
      layer_norm(p + ".attn.q_norm", qk_norm_dim);
      layer_norm(p + ".attn.k_norm", qk_norm_dim);
    }
    linear(p + ".attn.proj", dim, dim);
    add(p + ".ls1.gamma", {dim}, WeightKind::LayerScale);
    layer_norm(p + ".norm2", dim);
    linear(p + ".mlp.fc1", hidden, dim);
    linear(p + ".mlp.fc2", dim, hidden);
    add(p + ".ls2.gamma", {dim}, WeightKind::LayerScale);
  }

  void fusion_block(const std::string& p, int64_t f, bool has_residual) {
    conv(p + ".out_conv", f, f, 1);
    for (const char* unit : {".resConfUnit1", ".resConfUnit2"}) {
      if (!has_residual && std::string(unit) == ".resConfUnit1") continue;
      conv(p + unit + ".conv1", f, f, 3);
      conv(p + unit + ".conv2", f, f, 3);
    }
  }

  void dpt_head(const std::string& p, const ModelConfig& c, const DptOutput& output) {
    const int64_t dim_in = 2 * int64_t{c.embed_dim};
    const auto& oc = c.dpt_out_channels;
    const int64_t f = c.dpt_features;
    layer_norm(p + ".norm", dim_in);
    for (size_t k = 0; k < oc.size(); ++k) conv(p + ".projects." + std::to_string(k), oc[k], dim_in, 1);
    // Fixed resampling of the four taps: x4 and x2 transposed convs, identity, stride-2 conv.
    conv_transpose(p + ".resize_layers.0", oc[0], oc[0], 4);
    conv_transpose(p + ".resize_layers.1", oc[1], oc[1], 2);
    conv(p + ".resize_layers.3", oc[3], oc[3], 3);
    for (size_t k = 0; k < oc.size(); ++k)
      conv(p + ".scratch.layer" + std::to_string(k + 1) + "_rn", f, oc[k], 3, /*bias=*/false);
    for (int r = 1; r <= 4; ++r) fusion_block(p + ".scratch.refinenet" + std::to_string(r), f, r != 4);
    conv(p + ".scratch.output_conv1", f / 2, f, 3);
    conv(p + ".scratch.output_conv2.0", c.dpt_head_features_2, f / 2, 3);
    conv(p + ".scratch.output_conv2.2", output.output_dim, c.dpt_head_features_2, 1);
    keep_f32(p + ".scratch.output_conv2.2");
  }
};

}  // namespace

const char* weight_kind_name(WeightKind kind) {
  switch (kind) {
    case WeightKind::Linear: return "linear";
    case WeightKind::Conv: return "conv";
    case WeightKind::ConvTranspose: return "conv_transpose";
    case WeightKind::Bias: return "bias";
    case WeightKind::LayerNormWeight: return "layer_norm_weight";
    case WeightKind::LayerNormBias: return "layer_norm_bias";
    case WeightKind::LayerScale: return "layer_scale";
    case WeightKind::Token: return "token";
  }
  return "?";
}

int64_t WeightSpec::numel() const {
  int64_t n = 1;
  for (int64_t d : shape) n *= d;
  return n;
}

std::vector<WeightSpec> weight_manifest(const ModelConfig& c) {
  c.check_supported();
  const double rel_hidden_f = c.rel_pose_dim * c.rel_pose_mlp_ratio;
  if (rel_hidden_f != std::floor(rel_hidden_f))
    throw ConfigError("config: rel_pose_dim x rel_pose_mlp_ratio is not an integer");
  const int64_t rel_hidden = static_cast<int64_t>(rel_hidden_f);
  const int64_t E = c.embed_dim, V = c.vit_embed_dim, R = c.num_register_tokens, D = c.rel_pose_dim;

  ManifestBuilder b;
  b.token("scale_token", {E});
  b.token("aggregator.camera_token_norm", {1, 1, E});
  b.token("aggregator.register_token_norm", {1, R, E});
  // Two-slot keyframe/normal tokens: created by the module, never read with
  // disable_keyframe_distinction (spec section 0.1).
  b.token("aggregator.camera_token", {1, 2, 1, E}, false);
  b.token("aggregator.register_token", {1, 2, R, E}, false);

  const std::string vit = "aggregator.patch_embed";
  b.token(vit + ".cls_token", {1, 1, V});
  b.token(vit + ".pos_embed", {1, 1 + int64_t{c.pos_embed_grid} * c.pos_embed_grid, V});
  b.token(vit + ".register_tokens", {1, R, V});
  b.token(vit + ".mask_token", {1, V}, false);  // DINOv2 masked-token training only
  b.conv(vit + ".patch_embed.proj", V, 3, c.patch_size);
  b.keep_f32(vit + ".patch_embed.proj");
  for (int i = 0; i < c.vit_depth; ++i) b.block(vit + ".blocks." + std::to_string(i), V, c.vit_mlp_hidden, 0);
  b.layer_norm(vit + ".norm", V);

  for (const char* kind : {"frame_blocks", "global_blocks"})
    for (int i = 0; i < c.depth; ++i)
      b.block(std::string("aggregator.") + kind + "." + std::to_string(i), E, c.mlp_hidden, c.head_dim);

  b.dpt_head("point_head", c, c.point_head);
  b.dpt_head("depth_head", c, c.depth_head);

  const std::string rel = "rel_pose_head";
  const int64_t P = ModelConfig::kPoseEncodingDim;
  b.token(rel + ".empty_pose_tokens", {1, 1, P});
  for (int i = 0; i < c.rel_pose_trunk_depth; ++i) b.block(rel + ".trunk." + std::to_string(i), D, rel_hidden, 0);
  b.layer_norm(rel + ".token_norm", D);
  b.layer_norm(rel + ".trunk_norm", D);
  b.linear(rel + ".embed_pose", D, P);
  b.linear(rel + ".poseLN_modulation.1", 3 * D, D);
  b.linear(rel + ".pose_branch.fc1", c.rel_pose_pose_branch_hidden, D);
  b.linear(rel + ".pose_branch.fc2", P, c.rel_pose_pose_branch_hidden);
  b.keep_f32(rel + ".embed_pose");
  b.keep_f32(rel + ".pose_branch.fc2");

  // nn.Sequential(Linear, ReLU, Linear, ReLU, Linear): linears at even indices.
  for (size_t i = 0; i + 1 < c.scale_head.size(); ++i)
    b.linear("scale_head." + std::to_string(2 * i), c.scale_head[i + 1], c.scale_head[i]);
  if (c.scale_head.size() > 1) b.keep_f32("scale_head." + std::to_string(2 * (c.scale_head.size() - 2)));
  return b.specs;
}

int64_t parameter_count(const std::vector<WeightSpec>& manifest) {
  int64_t n = 0;
  for (const auto& w : manifest) n += w.numel();
  return n;
}

}  // namespace longstream::weights
