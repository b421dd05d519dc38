#pragma once
// The model configuration: every hyperparameter of the LongStream network, read from
// the `config` JSON stored in a weight file's __metadata__ (schema: docs/formats.md,
// ../shared/golden/README.md section 2). Nothing in the engine hard-codes the released
// sizes; they all come from here.
//
//   auto file = SafetensorsFile::open("longstream.safetensors");
//   ModelConfig cfg = config_from_weights(file);        // throws ConfigError
//   cfg.embed_dim, cfg.dpt_layers, cfg.patch_grid(), ...
//
// ModelConfig::released() is the official configs/longstream_infer.yaml configuration.
// The JSON keys, their rules and their order are one table: model_config_fields.cpp.
#include <array>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace longstream::weights {

class SafetensorsFile;

class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct ImageNormalization {
  std::array<double, 3> mean{};
  std::array<double, 3> std{};
  bool operator==(const ImageNormalization&) const = default;
};

// Output convolution of a DPT head and the activations applied to it.
struct DptOutput {
  int output_dim = 0;            // channels of the last conv (point 4 = xyz+conf, depth 2)
  std::string activation;        // "inv_log" (points), "exp" (depth)
  std::string conf_activation;   // "expp1"
  bool operator==(const DptOutput&) const = default;
};

struct ModelConfig {
  // --- input ---------------------------------------------------------------------
  std::string case_name;          // JSON "case"; free text
  int image_height = 0;           // nominal input size (multiples of patch_size)
  int image_width = 0;
  int num_frames = 0;             // optional, 0 = not fixed
  int patch_size = 0;
  int pos_embed_img_size = 0;     // image size the ViT positional table was trained for
  int pos_embed_grid = 0;         // table is (1 + grid^2) x vit_embed_dim
  ImageNormalization image_normalization;

  // --- DINOv2 patch encoder ------------------------------------------------------
  int vit_embed_dim = 0, vit_depth = 0, vit_heads = 0, vit_head_dim = 0;
  double vit_mlp_ratio = 0;
  int vit_mlp_hidden = 0;
  bool vit_qkv_bias = true, vit_qk_norm = false, vit_layerscale = true;
  std::string vit_ffn;            // "mlp"
  std::string vit_activation;     // "gelu_erf"
  double vit_layer_norm_eps = 0;  // final norm
  double vit_block_norm_eps = 0;  // norm1/norm2 of the blocks
  bool vit_interpolate_antialias = true;
  double vit_interpolate_offset = 0;
  int num_register_tokens = 0;
  bool vit_cls_token = true;

  // --- aggregator (alternating frame / global blocks) -----------------------------
  int embed_dim = 0, depth = 0, num_heads = 0, head_dim = 0;
  double mlp_ratio = 0;
  int mlp_hidden = 0;
  std::vector<std::string> aa_order;  // ["frame", "global"]
  int aa_block_size = 0;
  bool qkv_bias = true, proj_bias = true, ffn_bias = true, qk_norm = true;
  std::string aggregator_activation;  // "gelu_erf"
  double aggregator_block_norm_eps = 0, aggregator_qk_norm_eps = 0;
  std::string rope;                   // "2d"
  double rope_freq = 0;

  // --- architecture switches (the engine implements the released values) --------
  bool use_role_embedding = false, enable_scale_token = true, disable_keyframe_distinction = true;
  bool use_segment_mask = false, enable_camera_head = false, use_3d_rope = false;
  int model_window_size = 0;          // longstream_cfg.window_size (batch "window" mask)

  // --- relative pose head ---------------------------------------------------------
  int rel_pose_dim = 0, rel_pose_trunk_depth = 0, rel_pose_heads = 0, rel_pose_head_dim = 0;
  double rel_pose_mlp_ratio = 0;
  int rel_pose_iterations = 0;
  std::string rel_pose_mode, rel_pose_trans_act, rel_pose_quat_act, rel_pose_fl_act;
  bool rel_pose_use_kf_role_embed = false, rel_pose_use_pair_cross_attn = false, rel_pose_use_precat = false;
  bool rel_pose_use_global_scale = false, rel_pose_detach_reference = false;
  double rel_pose_block_norm_eps = 0, rel_pose_token_norm_eps = 0, rel_pose_trunk_norm_eps = 0;
  double rel_pose_adaln_norm_eps = 0;
  bool rel_pose_adaln_norm_affine = false, rel_pose_qk_norm = false;
  std::string rel_pose_activation, rel_pose_modulation_act;
  int rel_pose_pose_branch_hidden = 0;

  // --- scale head -----------------------------------------------------------------
  std::vector<int> scale_head;        // layer widths, input first: [2*embed_dim, 256, 128, 1]
  std::string scale_head_act, scale_output;

  // --- DPT heads (point and depth share the trunk layout) -------------------------
  int dpt_features = 0;
  std::vector<int> dpt_out_channels;  // 4 entries
  std::vector<int> dpt_layers;        // 4 tapped aggregator layers
  int dpt_head_features_2 = 0;
  double dpt_norm_eps = 0;
  int dpt_frames_chunk_size = 0;
  bool dpt_pos_embed = true;
  double dpt_pos_embed_ratio = 0, dpt_pos_embed_omega0 = 0;
  DptOutput point_head, depth_head;

  // --- inference protocol ---------------------------------------------------------
  std::string keyframe_mode;          // "fixed"
  int keyframe_stride = 0;
  bool keyframe_force_first = true;
  int refresh = 0;
  int window_size = 0;                // inference window W
  bool streaming_keep_first_frame_anchor = true;
  std::string attention_mode_batch;   // "causal"

  // --- provenance and documentation (optional; not used for computation) ----------
  int64_t weight_seed = -1;           // -1 = absent
  std::string weight_init_json;       // raw JSON text, empty = absent
  int64_t num_parameters = -1;        // declared count, -1 = absent
  std::string vit_block, vit_pos_embed_interpolation, rope_positions, pose_encoding, dpt_upsample;

  // --- derived ----------------------------------------------------------------------
  int patch_grid_h() const { return image_height / patch_size; }
  int patch_grid_w() const { return image_width / patch_size; }
  int num_patches() const { return patch_grid_h() * patch_grid_w(); }
  // camera + registers + scale token come first in each aggregator frame.
  int patch_start_idx() const { return 1 + num_register_tokens + (enable_scale_token ? 1 : 0); }
  int tokens_per_frame() const { return patch_start_idx() + num_patches(); }
  static constexpr int kPoseEncodingDim = 9;  // t(3), quaternion xyzw (4), fov_h, fov_w

  // Parses a JSON object. Throws ConfigError naming the first missing or invalid field.
  static ModelConfig parse(const std::string& json_text);
  // The released configuration (configs/longstream_infer.yaml of the official repo);
  // written in builtin_configs.cpp with the other presets.
  static ModelConfig released();
  // Compact JSON with every field; parse(to_json()) == *this.
  std::string to_json() const;
  // Throws ConfigError listing every switch whose value the engine does not implement
  // (e.g. enable_camera_head = true). parse() does not call it.
  void check_supported() const;

  bool operator==(const ModelConfig&) const = default;
};

// Reads the `config` entry of a weight file's metadata. Throws ConfigError
// ("<file>: ...") when it is absent or invalid.
ModelConfig config_from_weights(const SafetensorsFile& file);

}  // namespace longstream::weights
