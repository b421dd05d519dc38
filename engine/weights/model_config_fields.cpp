#include "engine/weights/model_config_fields.hpp"

#include <algorithm>

namespace longstream::weights::config_fields {

namespace {

using C = ModelConfig;
using enum Rule;
using enum Group;

// Derived values, written so a reader sees the token layout without recomputing it.
ConfigJson patch_grid(const C& c) { return {c.patch_grid_h(), c.patch_grid_w()}; }
ConfigJson num_patches(const C& c) { return c.num_patches(); }
ConfigJson tokens_per_frame(const C& c) { return c.tokens_per_frame(); }
ConfigJson patch_start_idx(const C& c) { return c.patch_start_idx(); }
ConfigJson token_layout(const C& c) {
  ConfigJson layout = ConfigJson::array();
  layout.push_back("camera(1)");
  layout.push_back("register(" + std::to_string(c.num_register_tokens) + ")");
  if (c.enable_scale_token) layout.push_back("scale(1)");
  layout.push_back("patch(" + std::to_string(c.num_patches()) + ")");
  return layout;
}

constexpr Field kFields[] = {
    {"case", kOptionalString, &C::case_name, kInput},
    {"image_height", kPositive, &C::image_height, kInput},
    {"image_width", kPositive, &C::image_width, kInput},
    {"num_frames", kOptionalNonNegative, &C::num_frames, kInput},
    {"patch_size", kPositive, &C::patch_size, kInput},
    {"patch_grid", kDerived, &patch_grid},
    {"num_patches", kDerived, &num_patches},
    {"pos_embed_img_size", kPositive, &C::pos_embed_img_size, kInput},
    {"pos_embed_grid", kPositive, &C::pos_embed_grid, kInput},

    {"vit_embed_dim", kPositive, &C::vit_embed_dim},
    {"vit_depth", kPositive, &C::vit_depth},
    {"vit_heads", kPositive, &C::vit_heads},
    {"vit_head_dim", kPositive, &C::vit_head_dim},
    {"vit_mlp_ratio", kPositiveNumber, &C::vit_mlp_ratio},
    {"vit_mlp_hidden", kPositive, &C::vit_mlp_hidden},
    {"vit_qkv_bias", kBoolean, &C::vit_qkv_bias},
    {"vit_qk_norm", kBoolean, &C::vit_qk_norm},
    {"vit_layerscale", kBoolean, &C::vit_layerscale},
    {"vit_ffn", kString, &C::vit_ffn},
    {"vit_activation", kString, &C::vit_activation},
    {"vit_block", kOptionalString, &C::vit_block, kNotes},
    {"vit_layer_norm_eps", kPositiveNumber, &C::vit_layer_norm_eps},
    {"vit_block_norm_eps", kPositiveNumber, &C::vit_block_norm_eps},
    {"vit_interpolate_antialias", kBoolean, &C::vit_interpolate_antialias},
    {"vit_interpolate_offset", kAnyNumber, &C::vit_interpolate_offset},
    {"vit_pos_embed_interpolation", kOptionalString, &C::vit_pos_embed_interpolation, kNotes},
    {"num_register_tokens", kNonNegative, &C::num_register_tokens},
    {"vit_cls_token", kBoolean, &C::vit_cls_token},
    {"image_normalization", kNormalization, &C::image_normalization, kInput},

    {"embed_dim", kPositive, &C::embed_dim},
    {"depth", kPositive, &C::depth},
    {"num_heads", kPositive, &C::num_heads},
    {"head_dim", kPositive, &C::head_dim},
    {"mlp_ratio", kPositiveNumber, &C::mlp_ratio},
    {"mlp_hidden", kPositive, &C::mlp_hidden},
    {"aa_order", kStringList, &C::aa_order},
    {"aa_block_size", kPositive, &C::aa_block_size},
    {"qkv_bias", kBoolean, &C::qkv_bias},
    {"proj_bias", kBoolean, &C::proj_bias},
    {"ffn_bias", kBoolean, &C::ffn_bias},
    {"qk_norm", kBoolean, &C::qk_norm},
    {"aggregator_activation", kString, &C::aggregator_activation},
    {"aggregator_block_norm_eps", kPositiveNumber, &C::aggregator_block_norm_eps},
    {"aggregator_qk_norm_eps", kPositiveNumber, &C::aggregator_qk_norm_eps},
    {"rope", kString, &C::rope},
    {"rope_freq", kPositiveNumber, &C::rope_freq},
    {"rope_positions", kOptionalString, &C::rope_positions, kNotes},
    {"tokens_per_frame", kDerived, &tokens_per_frame},
    {"token_layout", kDerived, &token_layout},
    {"patch_start_idx", kDerived, &patch_start_idx},

    {"use_role_embedding", kBoolean, &C::use_role_embedding},
    {"enable_scale_token", kBoolean, &C::enable_scale_token},
    {"disable_keyframe_distinction", kBoolean, &C::disable_keyframe_distinction},
    {"use_segment_mask", kBoolean, &C::use_segment_mask},
    {"enable_camera_head", kBoolean, &C::enable_camera_head},
    {"use_3d_rope", kBoolean, &C::use_3d_rope},
    {"model_window_size", kPositive, &C::model_window_size},

    {"rel_pose_dim", kPositive, &C::rel_pose_dim},
    {"rel_pose_trunk_depth", kPositive, &C::rel_pose_trunk_depth},
    {"rel_pose_heads", kPositive, &C::rel_pose_heads},
    {"rel_pose_head_dim", kPositive, &C::rel_pose_head_dim},
    {"rel_pose_mlp_ratio", kPositiveNumber, &C::rel_pose_mlp_ratio},
    {"rel_pose_iterations", kPositive, &C::rel_pose_iterations},
    {"rel_pose_mode", kString, &C::rel_pose_mode},
    {"rel_pose_trans_act", kString, &C::rel_pose_trans_act},
    {"rel_pose_quat_act", kString, &C::rel_pose_quat_act},
    {"rel_pose_fl_act", kString, &C::rel_pose_fl_act},
    {"rel_pose_use_kf_role_embed", kBoolean, &C::rel_pose_use_kf_role_embed},
    {"rel_pose_use_pair_cross_attn", kBoolean, &C::rel_pose_use_pair_cross_attn},
    {"rel_pose_use_precat", kBoolean, &C::rel_pose_use_precat},
    {"rel_pose_use_global_scale", kBoolean, &C::rel_pose_use_global_scale},
    {"rel_pose_detach_reference", kBoolean, &C::rel_pose_detach_reference},
    {"rel_pose_block_norm_eps", kPositiveNumber, &C::rel_pose_block_norm_eps},
    {"rel_pose_token_norm_eps", kPositiveNumber, &C::rel_pose_token_norm_eps},
    {"rel_pose_trunk_norm_eps", kPositiveNumber, &C::rel_pose_trunk_norm_eps},
    {"rel_pose_adaln_norm_eps", kPositiveNumber, &C::rel_pose_adaln_norm_eps},
    {"rel_pose_adaln_norm_affine", kBoolean, &C::rel_pose_adaln_norm_affine},
    {"rel_pose_qk_norm", kBoolean, &C::rel_pose_qk_norm},
    {"rel_pose_activation", kString, &C::rel_pose_activation},
    {"rel_pose_modulation_act", kString, &C::rel_pose_modulation_act},
    {"rel_pose_pose_branch_hidden", kPositive, &C::rel_pose_pose_branch_hidden},
    {"pose_encoding", kOptionalString, &C::pose_encoding, kNotes},

    {.key = "scale_head", .rule = kIntList, .member = &C::scale_head, .min_size = 2, .min_value = 1},
    {"scale_head_act", kString, &C::scale_head_act},
    {"scale_output", kString, &C::scale_output},

    {"dpt_features", kPositive, &C::dpt_features},
    {.key = "dpt_out_channels", .rule = kIntList, .member = &C::dpt_out_channels, .min_size = 1, .min_value = 1},
    {.key = "dpt_layers", .rule = kIntList, .member = &C::dpt_layers, .min_size = 1, .min_value = 0},
    {"dpt_head_features_2", kPositive, &C::dpt_head_features_2},
    {"dpt_norm_eps", kPositiveNumber, &C::dpt_norm_eps},
    {"dpt_frames_chunk_size", kPositive, &C::dpt_frames_chunk_size},
    {"dpt_pos_embed", kBoolean, &C::dpt_pos_embed},
    {"dpt_pos_embed_ratio", kAnyNumber, &C::dpt_pos_embed_ratio},
    {"dpt_pos_embed_omega0", kPositiveNumber, &C::dpt_pos_embed_omega0},
    {"dpt_upsample", kOptionalString, &C::dpt_upsample, kNotes},
    {"point_head", kDptOutput, &C::point_head},
    {"depth_head", kDptOutput, &C::depth_head},

    {"keyframe_mode", kString, &C::keyframe_mode},
    {"keyframe_stride", kPositive, &C::keyframe_stride},
    {"keyframe_force_first", kBoolean, &C::keyframe_force_first},
    {"refresh", kPositive, &C::refresh},
    {"window_size", kPositive, &C::window_size},
    {"streaming_keep_first_frame_anchor", kBoolean, &C::streaming_keep_first_frame_anchor},
    {"attention_mode_batch", kString, &C::attention_mode_batch},

    {"weight_seed", kOptionalCount, &C::weight_seed},
    {"weight_init", kOptionalJson, &C::weight_init_json},
    {"num_parameters", kOptionalCount, &C::num_parameters},
};

// The member type each rule reads and writes (the variant alternative it must hold).
template <typename T>
constexpr bool holds(const Field& f) {
  return std::holds_alternative<T>(f.member);
}
constexpr bool member_fits_rule(const Field& f) {
  switch (f.rule) {
    case kPositive: case kNonNegative: case kOptionalNonNegative: return holds<int C::*>(f);
    case kPositiveNumber: case kAnyNumber: return holds<double C::*>(f);
    case kBoolean: return holds<bool C::*>(f);
    case kString: case kOptionalString: case kOptionalJson: return holds<std::string C::*>(f);
    case kIntList: return holds<std::vector<int> C::*>(f);
    case kStringList: return holds<std::vector<std::string> C::*>(f);
    case kDptOutput: return holds<DptOutput C::*>(f);
    case kNormalization: return holds<ImageNormalization C::*>(f);
    case kOptionalCount: return holds<int64_t C::*>(f);
    case kDerived: return holds<Derived>(f);
  }
  return false;
}
static_assert(std::ranges::all_of(kFields, member_fits_rule), "a field's member type does not fit its rule");

template <typename T>
T& at(const Field& f, C& c) {
  return c.*std::get<T C::*>(f.member);
}
template <typename T>
const T& at(const Field& f, const C& c) {
  return c.*std::get<T C::*>(f.member);
}

}  // namespace

std::span<const Field> fields() { return kFields; }

void read(const Field& f, const ConfigObject& obj, ModelConfig& c) {
  const char* k = f.key;
  switch (f.rule) {
    case kPositive: at<int>(f, c) = obj.positive(k); return;
    case kNonNegative: at<int>(f, c) = obj.non_negative(k); return;
    case kOptionalNonNegative: at<int>(f, c) = obj.present(k) ? obj.non_negative(k) : 0; return;
    case kPositiveNumber: at<double>(f, c) = obj.positive_number(k); return;
    case kAnyNumber: at<double>(f, c) = obj.any_number(k); return;
    case kBoolean: at<bool>(f, c) = obj.boolean(k); return;
    case kString: at<std::string>(f, c) = obj.string(k); return;
    case kOptionalString: at<std::string>(f, c) = obj.optional_string(k); return;
    case kIntList: at<std::vector<int>>(f, c) = obj.int_list(k, f.min_size, f.min_value); return;
    case kStringList: at<std::vector<std::string>>(f, c) = obj.string_list(k); return;
    case kDptOutput: at<DptOutput>(f, c) = obj.dpt_output(k); return;
    case kNormalization: at<ImageNormalization>(f, c) = obj.normalization(k); return;
    case kOptionalCount: at<int64_t>(f, c) = obj.present(k) ? obj.integer(k, obj.need(k), 0) : -1; return;
    case kOptionalJson: at<std::string>(f, c) = obj.present(k) ? obj.need(k).dump() : std::string(); return;
    case kDerived: return;
  }
}

void write(const Field& f, const ModelConfig& c, ConfigJson& obj) {
  const char* k = f.key;
  switch (f.rule) {
    case kPositive: case kNonNegative: obj[k] = at<int>(f, c); return;
    case kOptionalNonNegative:
      if (at<int>(f, c) > 0) obj[k] = at<int>(f, c);
      return;
    case kPositiveNumber: case kAnyNumber: obj[k] = at<double>(f, c); return;
    case kBoolean: obj[k] = at<bool>(f, c); return;
    case kString: obj[k] = at<std::string>(f, c); return;
    case kOptionalString:
      if (!at<std::string>(f, c).empty()) obj[k] = at<std::string>(f, c);
      return;
    case kIntList: obj[k] = at<std::vector<int>>(f, c); return;
    case kStringList: obj[k] = at<std::vector<std::string>>(f, c); return;
    case kDptOutput: {
      const DptOutput& h = at<DptOutput>(f, c);
      obj[k] = ConfigJson{{"output_dim", h.output_dim}, {"activation", h.activation}, {"conf_activation", h.conf_activation}};
      return;
    }
    case kNormalization: {
      const ImageNormalization& n = at<ImageNormalization>(f, c);
      obj[k] = {{"mean", n.mean}, {"std", n.std}};
      return;
    }
    case kOptionalCount:
      if (at<int64_t>(f, c) >= 0) obj[k] = at<int64_t>(f, c);
      return;
    case kOptionalJson:
      if (!at<std::string>(f, c).empty()) obj[k] = ConfigJson::parse(at<std::string>(f, c));
      return;
    case kDerived: obj[k] = std::get<Derived>(f.member)(c); return;
  }
}

}  // namespace longstream::weights::config_fields
