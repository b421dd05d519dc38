#include "engine/weights/model_config.hpp"

#include "engine/weights/config_object.hpp"
#include "engine/weights/model_config_fields.hpp"
#include "engine/weights/safetensors.hpp"

namespace longstream::weights {

namespace {

void require(bool ok, const std::string& problem) {
  if (!ok) config_fail(problem);
}

// Relations between fields, and the derived fields a config may carry (to_json writes
// them) checked against the values they derive from.
void check_consistency(const ModelConfig& c, const ConfigObject& f) {
  auto s = [](auto v) { return std::to_string(v); };
  // Products of int fields in 64 bits: huge values must be rejected, not overflow.
  auto mul = [](int a, int b) { return int64_t{a} * int64_t{b}; };
  require(c.image_height % c.patch_size == 0 && c.image_width % c.patch_size == 0,
          "image_height " + s(c.image_height) + " and image_width " + s(c.image_width) +
              " must be multiples of patch_size " + s(c.patch_size));
  // num_patches(), patch_start_idx() and tokens_per_frame() are ints.
  require(mul(c.patch_grid_h(), c.patch_grid_w()) + 2 + c.num_register_tokens <= std::numeric_limits<int>::max(),
          "image_height x image_width is too large for patch_size " + s(c.patch_size) + " (too many tokens per frame)");
  require(mul(c.pos_embed_grid, c.patch_size) == c.pos_embed_img_size,
          "pos_embed_grid " + s(c.pos_embed_grid) + " x patch_size must equal pos_embed_img_size " +
              s(c.pos_embed_img_size));
  require(mul(c.vit_heads, c.vit_head_dim) == c.vit_embed_dim, "vit_heads x vit_head_dim must equal vit_embed_dim");
  require(mul(c.num_heads, c.head_dim) == c.embed_dim, "num_heads x head_dim must equal embed_dim");
  require(mul(c.rel_pose_heads, c.rel_pose_head_dim) == c.rel_pose_dim,
          "rel_pose_heads x rel_pose_head_dim must equal rel_pose_dim");
  require(c.vit_embed_dim == c.embed_dim, "vit_embed_dim must equal embed_dim (patch tokens enter the aggregator)");
  require(c.rel_pose_dim == mul(2, c.embed_dim), "rel_pose_dim must be 2 x embed_dim (frame and global outputs are concatenated)");
  require(c.scale_head.front() == mul(2, c.embed_dim) && c.scale_head.back() == 1,
          "scale_head must start with 2 x embed_dim and end with 1");
  require(c.dpt_out_channels.size() == 4, "dpt_out_channels must have 4 entries");
  require(c.dpt_layers.size() == 4, "dpt_layers must have 4 entries");
  for (int l : c.dpt_layers)
    require(l < c.depth, "dpt_layers entry " + s(l) + " is not below depth " + s(c.depth));
  require(c.dpt_features % 2 == 0, "dpt_features must be even");
  if (f.present("num_patches"))
    require(f.int_at_least("num_patches", 0) == c.num_patches(), "num_patches disagrees with the image size");
  if (f.present("patch_start_idx"))
    require(f.int_at_least("patch_start_idx", 0) == c.patch_start_idx(), "patch_start_idx disagrees with the token layout");
  if (f.present("tokens_per_frame"))
    require(f.int_at_least("tokens_per_frame", 0) == c.tokens_per_frame(), "tokens_per_frame disagrees with the token layout");
  if (f.present("patch_grid")) {
    auto g = f.int_list("patch_grid", 2, 0);
    require(g.size() == 2 && g[0] == c.patch_grid_h() && g[1] == c.patch_grid_w(),
            "patch_grid disagrees with the image size");
  }
}

}  // namespace

ModelConfig ModelConfig::parse(const std::string& json_text) {
  ConfigJson obj;
  try {
    obj = ConfigJson::parse(json_text);
  } catch (const nlohmann::json::exception& e) {
    std::string msg = e.what();
    for (char& ch : msg)
      if (ch == '\n' || ch == '\r') ch = ' ';
    config_fail("not valid JSON: " + msg);
  }
  if (!obj.is_object()) config_fail("not a JSON object");
  const ConfigObject f(obj);
  ModelConfig c;
  using config_fields::Group;
  for (Group group : {Group::kInput, Group::kModel, Group::kNotes})
    for (const auto& field : config_fields::fields())
      if (field.group == group) config_fields::read(field, f, c);
  check_consistency(c, f);
  return c;
}

std::string ModelConfig::to_json() const {
  ConfigJson j = ConfigJson::object();
  for (const auto& field : config_fields::fields()) config_fields::write(field, *this, j);
  return j.dump();
}

void ModelConfig::check_supported() const {
  std::string bad;
  auto expect = [&bad](bool ok, const std::string& what) {
    if (!ok) bad += (bad.empty() ? "" : ", ") + what;
  };
  expect(!use_role_embedding, "use_role_embedding=true");
  expect(enable_scale_token, "enable_scale_token=false");
  expect(disable_keyframe_distinction, "disable_keyframe_distinction=false");
  expect(!use_segment_mask, "use_segment_mask=true");
  expect(!enable_camera_head, "enable_camera_head=true");
  expect(!use_3d_rope, "use_3d_rope=true");
  expect(aa_order == std::vector<std::string>{"frame", "global"}, "aa_order other than [frame, global]");
  expect(aa_block_size == 1, "aa_block_size=" + std::to_string(aa_block_size));
  expect(vit_qkv_bias && !vit_qk_norm && vit_layerscale && vit_cls_token, "a ViT block variant (qkv_bias/qk_norm/layerscale/cls_token)");
  expect(vit_ffn == "mlp", "vit_ffn=" + vit_ffn);
  expect(vit_activation == "gelu_erf", "vit_activation=" + vit_activation);
  expect(qkv_bias && proj_bias && ffn_bias && qk_norm, "an aggregator block variant (qkv/proj/ffn bias, qk_norm)");
  expect(aggregator_activation == "gelu_erf", "aggregator_activation=" + aggregator_activation);
  expect(rope == "2d", "rope=" + rope);
  expect(rel_pose_mode == "SE3", "rel_pose_mode=" + rel_pose_mode);
  expect(!rel_pose_use_kf_role_embed && !rel_pose_use_pair_cross_attn && !rel_pose_use_precat && !rel_pose_use_global_scale,
         "a rel-pose reference variant (kf_role_embed/pair_cross_attn/precat/global_scale)");
  expect(!rel_pose_qk_norm && !rel_pose_adaln_norm_affine, "rel_pose_qk_norm or rel_pose_adaln_norm_affine");
  expect(rel_pose_trans_act == "linear" && rel_pose_quat_act == "linear" && rel_pose_fl_act == "relu",
         "rel-pose activations " + rel_pose_trans_act + "/" + rel_pose_quat_act + "/" + rel_pose_fl_act);
  expect(rel_pose_activation == "gelu_erf" && rel_pose_modulation_act == "silu", "rel-pose block activations");
  expect(scale_head_act == "relu" && scale_output == "exp", "scale head activations");
  expect(point_head.activation == "inv_log" && point_head.conf_activation == "expp1", "point_head activations");
  expect(depth_head.activation == "exp" && depth_head.conf_activation == "expp1", "depth_head activations");
  expect(dpt_pos_embed, "dpt_pos_embed=false");
  expect(keyframe_mode == "fixed", "keyframe_mode=" + keyframe_mode);
  if (!bad.empty()) throw ConfigError("config: not supported by this engine: " + bad);
}

ModelConfig config_from_weights(const SafetensorsFile& file) {
  auto it = file.metadata().find("config");
  if (it == file.metadata().end())
    throw ConfigError(file.path() + ": no 'config' entry in the metadata (convert the checkpoint with 'longstream convert')");
  try {
    return ModelConfig::parse(it->second);
  } catch (const ConfigError& e) {
    throw ConfigError(file.path() + ": " + e.what());
  }
}

}  // namespace longstream::weights
