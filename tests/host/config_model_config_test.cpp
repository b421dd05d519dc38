// ModelConfig: the tiny golden config parses to the README values, the released
// configuration matches configs/longstream_infer.yaml, JSON round trips, and bad
// configs give one-line errors naming the field.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "engine/weights/model_config.hpp"
#include "tests/host/convert_test_archive.hpp"
#include "tests/support/golden.hpp"

namespace longstream::weights {
namespace {

using longstream::testing::golden_file;

ModelConfig tiny() { return config_from_weights(golden_file("tiny_weights.safetensors")); }

std::string tiny_text() { return golden_file("tiny_weights.safetensors").metadata().at("config"); }

std::string parse_error(const std::string& text) {
  try {
    ModelConfig::parse(text);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

// The tiny config with one field replaced (or removed when `value` is null).
std::string tiny_with(const std::string& key, const nlohmann::json& value, bool remove = false) {
  auto j = nlohmann::ordered_json::parse(tiny_text());
  if (remove) j.erase(key);
  else j[key] = value;
  return j.dump();
}

TEST(ConfigModelConfig, TinyConfigFromWeightsMetadata) {
  const ModelConfig c = tiny();
  EXPECT_EQ(c.case_name, "tiny");
  EXPECT_EQ(c.image_height, 56);
  EXPECT_EQ(c.image_width, 70);
  EXPECT_EQ(c.num_frames, 20);
  EXPECT_EQ(c.patch_size, 14);
  EXPECT_EQ(c.patch_grid_h(), 4);
  EXPECT_EQ(c.patch_grid_w(), 5);
  EXPECT_EQ(c.num_patches(), 20);
  EXPECT_EQ(c.pos_embed_img_size, 518);
  EXPECT_EQ(c.pos_embed_grid, 37);
  EXPECT_EQ(c.vit_embed_dim, 64);
  EXPECT_EQ(c.vit_depth, 2);
  EXPECT_EQ(c.vit_heads, 2);
  EXPECT_EQ(c.vit_head_dim, 32);
  EXPECT_EQ(c.vit_mlp_ratio, 4);
  EXPECT_EQ(c.vit_mlp_hidden, 256);
  EXPECT_TRUE(c.vit_qkv_bias);
  EXPECT_FALSE(c.vit_qk_norm);
  EXPECT_TRUE(c.vit_layerscale);
  EXPECT_EQ(c.vit_ffn, "mlp");
  EXPECT_EQ(c.vit_activation, "gelu_erf");
  EXPECT_EQ(c.vit_layer_norm_eps, 1e-6);
  EXPECT_EQ(c.vit_block_norm_eps, 1e-6);
  EXPECT_TRUE(c.vit_interpolate_antialias);
  EXPECT_EQ(c.vit_interpolate_offset, 0.0);
  EXPECT_EQ(c.num_register_tokens, 4);
  EXPECT_TRUE(c.vit_cls_token);
  EXPECT_EQ(c.image_normalization.mean, (std::array<double, 3>{0.485, 0.456, 0.406}));
  EXPECT_EQ(c.image_normalization.std, (std::array<double, 3>{0.229, 0.224, 0.225}));
  EXPECT_EQ(c.embed_dim, 64);
  EXPECT_EQ(c.depth, 24);
  EXPECT_EQ(c.num_heads, 4);
  EXPECT_EQ(c.head_dim, 16);
  EXPECT_EQ(c.mlp_ratio, 4.0);
  EXPECT_EQ(c.mlp_hidden, 256);
  EXPECT_EQ(c.aa_order, (std::vector<std::string>{"frame", "global"}));
  EXPECT_EQ(c.aa_block_size, 1);
  EXPECT_TRUE(c.qkv_bias && c.proj_bias && c.ffn_bias && c.qk_norm);
  EXPECT_EQ(c.aggregator_block_norm_eps, 1e-5);
  EXPECT_EQ(c.aggregator_qk_norm_eps, 1e-5);
  EXPECT_EQ(c.rope, "2d");
  EXPECT_EQ(c.rope_freq, 100);
  EXPECT_EQ(c.tokens_per_frame(), 26);
  EXPECT_EQ(c.patch_start_idx(), 6);
  EXPECT_FALSE(c.use_role_embedding);
  EXPECT_TRUE(c.enable_scale_token);
  EXPECT_TRUE(c.disable_keyframe_distinction);
  EXPECT_FALSE(c.use_segment_mask);
  EXPECT_FALSE(c.enable_camera_head);
  EXPECT_FALSE(c.use_3d_rope);
  EXPECT_EQ(c.model_window_size, 5);
  EXPECT_EQ(c.rel_pose_dim, 128);
  EXPECT_EQ(c.rel_pose_trunk_depth, 4);
  EXPECT_EQ(c.rel_pose_heads, 4);
  EXPECT_EQ(c.rel_pose_head_dim, 32);
  EXPECT_EQ(c.rel_pose_mlp_ratio, 4);
  EXPECT_EQ(c.rel_pose_iterations, 4);
  EXPECT_EQ(c.rel_pose_pose_branch_hidden, 64);
  EXPECT_EQ(c.rel_pose_mode, "SE3");
  EXPECT_EQ(c.rel_pose_trans_act, "linear");
  EXPECT_EQ(c.rel_pose_quat_act, "linear");
  EXPECT_EQ(c.rel_pose_fl_act, "relu");
  EXPECT_FALSE(c.rel_pose_use_kf_role_embed || c.rel_pose_use_pair_cross_attn || c.rel_pose_use_precat ||
               c.rel_pose_use_global_scale || c.rel_pose_detach_reference);
  EXPECT_EQ(c.rel_pose_block_norm_eps, 1e-5);
  EXPECT_EQ(c.rel_pose_token_norm_eps, 1e-5);
  EXPECT_EQ(c.rel_pose_trunk_norm_eps, 1e-5);
  EXPECT_EQ(c.rel_pose_adaln_norm_eps, 1e-6);
  EXPECT_FALSE(c.rel_pose_adaln_norm_affine);
  EXPECT_FALSE(c.rel_pose_qk_norm);
  EXPECT_EQ(c.rel_pose_activation, "gelu_erf");
  EXPECT_EQ(c.rel_pose_modulation_act, "silu");
  EXPECT_EQ(c.scale_head, (std::vector<int>{128, 256, 128, 1}));
  EXPECT_EQ(c.scale_head_act, "relu");
  EXPECT_EQ(c.scale_output, "exp");
  EXPECT_EQ(c.dpt_features, 32);
  EXPECT_EQ(c.dpt_out_channels, (std::vector<int>{16, 32, 64, 64}));
  EXPECT_EQ(c.dpt_layers, (std::vector<int>{4, 11, 17, 23}));
  EXPECT_EQ(c.dpt_head_features_2, 32);
  EXPECT_EQ(c.dpt_norm_eps, 1e-5);
  EXPECT_EQ(c.dpt_frames_chunk_size, 8);
  EXPECT_TRUE(c.dpt_pos_embed);
  EXPECT_EQ(c.dpt_pos_embed_ratio, 0.1);
  EXPECT_EQ(c.dpt_pos_embed_omega0, 100);
  EXPECT_EQ(c.point_head, (DptOutput{4, "inv_log", "expp1"}));
  EXPECT_EQ(c.depth_head, (DptOutput{2, "exp", "expp1"}));
  EXPECT_EQ(c.keyframe_mode, "fixed");
  EXPECT_EQ(c.keyframe_stride, 4);
  EXPECT_TRUE(c.keyframe_force_first);
  EXPECT_EQ(c.refresh, 3);
  EXPECT_EQ(c.window_size, 5);
  EXPECT_TRUE(c.streaming_keep_first_frame_anchor);
  EXPECT_EQ(c.attention_mode_batch, "causal");
  EXPECT_EQ(c.weight_seed, 20240611);
  EXPECT_EQ(c.num_parameters, 4079673);
  EXPECT_FALSE(c.weight_init_json.empty());
  EXPECT_NO_THROW(c.check_supported());
}

TEST(ConfigModelConfig, TinyConfigFileEqualsMetadata) {
  const std::string text = longstream::testing::read_file(longstream::testing::golden_path("checkpoints/tiny_config.json"));
  EXPECT_EQ(ModelConfig::parse(text), tiny());
}

TEST(ConfigModelConfig, ReleasedMatchesOfficialYaml) {
  const ModelConfig c = ModelConfig::released();
  EXPECT_NO_THROW(c.check_supported());
  EXPECT_EQ(c.image_width, 518);
  EXPECT_EQ(c.patch_size, 14);
  EXPECT_EQ(c.pos_embed_grid, 37);
  EXPECT_EQ(c.vit_embed_dim, 1024);
  EXPECT_EQ(c.vit_depth, 24);
  EXPECT_EQ(c.vit_heads, 16);
  EXPECT_EQ(c.vit_mlp_hidden, 4096);
  EXPECT_EQ(c.embed_dim, 1024);
  EXPECT_EQ(c.depth, 24);
  EXPECT_EQ(c.num_heads, 16);
  EXPECT_EQ(c.head_dim, 64);
  EXPECT_EQ(c.rel_pose_dim, 2048);
  EXPECT_EQ(c.rel_pose_trunk_depth, 4);
  EXPECT_EQ(c.rel_pose_heads, 16);
  EXPECT_EQ(c.rel_pose_iterations, 4);
  EXPECT_EQ(c.rel_pose_pose_branch_hidden, 1024);
  EXPECT_EQ(c.scale_head, (std::vector<int>{2048, 256, 128, 1}));
  EXPECT_EQ(c.dpt_features, 256);
  EXPECT_EQ(c.dpt_out_channels, (std::vector<int>{256, 512, 1024, 1024}));
  EXPECT_EQ(c.dpt_layers, (std::vector<int>{4, 11, 17, 23}));
  EXPECT_EQ(c.keyframe_stride, 8);
  EXPECT_EQ(c.refresh, 4);
  EXPECT_EQ(c.window_size, 48);
  EXPECT_EQ(c.model_window_size, 48);
  EXPECT_EQ(c.num_parameters, 1191159833);
  // Apart from the sizes the tiny case shrank, every switch and epsilon is the released one.
  ModelConfig t = tiny();
  EXPECT_EQ(t.rel_pose_block_norm_eps, c.rel_pose_block_norm_eps);
  EXPECT_EQ(t.rel_pose_adaln_norm_eps, c.rel_pose_adaln_norm_eps);
  EXPECT_EQ(t.vit_block_norm_eps, c.vit_block_norm_eps);
  EXPECT_EQ(t.aggregator_qk_norm_eps, c.aggregator_qk_norm_eps);
  EXPECT_EQ(t.dpt_head_features_2, c.dpt_head_features_2);
  EXPECT_EQ(t.dpt_frames_chunk_size, c.dpt_frames_chunk_size);
}

TEST(ConfigModelConfig, JsonRoundTrip) {
  for (const ModelConfig& c : {ModelConfig::released(), tiny()}) {
    const std::string text = c.to_json();
    EXPECT_EQ(text.find('\n'), std::string::npos);
    EXPECT_EQ(ModelConfig::parse(text), c);
    const auto j = nlohmann::json::parse(text);
    EXPECT_EQ(j.at("tokens_per_frame"), c.tokens_per_frame());
    EXPECT_EQ(j.at("patch_start_idx"), 6);
  }
}

TEST(ConfigModelConfig, MissingFieldIsNamed) {
  for (const char* key : {"embed_dim", "dpt_layers", "rel_pose_heads", "vit_block_norm_eps", "keyframe_stride",
                          "point_head", "image_normalization", "enable_camera_head"}) {
    const std::string msg = parse_error(tiny_with(key, nullptr, true));
    EXPECT_EQ(msg, std::string("config: missing required field '") + key + "'") << msg;
  }
}

TEST(ConfigModelConfig, InvalidFieldsAreNamed) {
  struct Case {
    const char* key;
    nlohmann::json value;
    const char* fragment;
  } cases[] = {
      {"embed_dim", "wide", "field 'embed_dim' must be an integer, got \"wide\""},
      {"depth", -3, "field 'depth' must be positive, got -3"},
      {"depth", 2.5, "field 'depth' must be an integer"},
      {"qk_norm", 1, "field 'qk_norm' must be true or false"},
      {"vit_layer_norm_eps", 0, "field 'vit_layer_norm_eps' must be positive"},
      {"dpt_layers", {4, 11, 17}, "dpt_layers must have 4 entries"},
      {"dpt_layers", {4, 11, 17, 24}, "dpt_layers entry 24 is not below depth 24"},
      {"num_heads", 3, "num_heads x head_dim must equal embed_dim"},
      {"image_width", 71, "must be multiples of patch_size"},
      {"patch_grid", {4, 6}, "patch_grid disagrees"},
      {"aa_order", "frame", "must be a list of strings"},
      {"point_head", {{"output_dim", 4}, {"activation", "inv_log"}}, "missing required field 'point_head.conf_activation'"},
      {"rel_pose_dim", 96, "rel_pose_heads x rel_pose_head_dim must equal rel_pose_dim"},
  };
  for (const auto& c : cases) {
    const std::string msg = parse_error(tiny_with(c.key, c.value));
    EXPECT_NE(msg.find(c.fragment), std::string::npos) << c.key << ": " << msg;
    EXPECT_EQ(msg.rfind("config: ", 0), 0u) << msg;
    EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
  }
  EXPECT_NE(parse_error("{not json").find("config: not valid JSON"), std::string::npos);
  EXPECT_EQ(parse_error("[1]"), "config: not a JSON object");
}

TEST(ConfigModelConfig, UnsupportedSwitchesAreListed) {
  ModelConfig c = tiny();
  c.enable_camera_head = true;
  c.use_3d_rope = true;
  try {
    c.check_supported();
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()), "config: not supported by this engine: enable_camera_head=true, use_3d_rope=true");
  }
}

TEST(ConfigModelConfig, MissingConfigMetadata) {
  const std::string header = R"({"__metadata__":{"other":"x"}})";
  std::string bytes(8, '\0');
  bytes[0] = static_cast<char>(header.size());
  bytes += header;
  auto f = SafetensorsFile::from_memory(reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size(), "w.safetensors");
  try {
    config_from_weights(f);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("w.safetensors: no 'config' entry in the metadata"), std::string::npos);
  }
}

}  // namespace
}  // namespace longstream::weights
