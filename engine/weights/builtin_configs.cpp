// The built-in model configurations, the one place their values are written.
#include "engine/weights/builtin_configs.hpp"

namespace longstream::weights {

// configs/longstream_infer.yaml of the official release.
ModelConfig ModelConfig::released() {
  ModelConfig c;
  c.case_name = "released";
  // Nominal input: a 4:3 frame after the official loader (640x480 -> 518x378). The
  // network accepts any size that is a multiple of the patch size.
  c.image_height = 378;
  c.image_width = 518;
  c.num_frames = 0;
  c.patch_size = 14;
  c.pos_embed_img_size = 518;
  c.pos_embed_grid = 37;
  c.image_normalization = {{0.485, 0.456, 0.406}, {0.229, 0.224, 0.225}};

  // DINOv2 ViT-L/14 with 4 registers.
  c.vit_embed_dim = 1024;
  c.vit_depth = 24;
  c.vit_heads = 16;
  c.vit_head_dim = 64;
  c.vit_mlp_ratio = 4;
  c.vit_mlp_hidden = 4096;
  c.vit_qkv_bias = true;
  c.vit_qk_norm = false;
  c.vit_layerscale = true;
  c.vit_ffn = "mlp";
  c.vit_activation = "gelu_erf";
  c.vit_block = "pre-norm block with LayerScale (DINOv2 vit_large)";
  c.vit_layer_norm_eps = 1e-6;
  c.vit_block_norm_eps = 1e-6;
  c.vit_interpolate_antialias = true;
  c.vit_interpolate_offset = 0.0;
  c.vit_pos_embed_interpolation = "bicubic with antialias to (H/14, W/14), float32";
  c.num_register_tokens = 4;
  c.vit_cls_token = true;

  c.embed_dim = 1024;
  c.depth = 24;
  c.num_heads = 16;
  c.head_dim = 64;
  c.mlp_ratio = 4.0;
  c.mlp_hidden = 4096;
  c.aa_order = {"frame", "global"};
  c.aa_block_size = 1;
  c.qkv_bias = c.proj_bias = c.ffn_bias = c.qk_norm = true;
  c.aggregator_activation = "gelu_erf";
  c.aggregator_block_norm_eps = 1e-5;
  c.aggregator_qk_norm_eps = 1e-5;
  c.rope = "2d";
  c.rope_freq = 100;
  c.rope_positions = "patch tokens at (row+1, col+1), special tokens at (0, 0)";

  c.use_role_embedding = false;
  c.enable_scale_token = true;
  c.disable_keyframe_distinction = true;
  c.use_segment_mask = false;
  c.enable_camera_head = false;
  c.use_3d_rope = false;
  c.model_window_size = 48;

  c.rel_pose_dim = 2048;
  c.rel_pose_trunk_depth = 4;
  c.rel_pose_heads = 16;
  c.rel_pose_head_dim = 128;
  c.rel_pose_mlp_ratio = 4;
  c.rel_pose_iterations = 4;
  c.rel_pose_mode = "SE3";
  c.rel_pose_trans_act = "linear";
  c.rel_pose_quat_act = "linear";
  c.rel_pose_fl_act = "relu";
  c.rel_pose_use_kf_role_embed = false;
  c.rel_pose_use_pair_cross_attn = false;
  c.rel_pose_use_precat = false;
  c.rel_pose_use_global_scale = false;
  c.rel_pose_detach_reference = false;
  c.rel_pose_block_norm_eps = 1e-5;
  c.rel_pose_token_norm_eps = 1e-5;
  c.rel_pose_trunk_norm_eps = 1e-5;
  c.rel_pose_adaln_norm_eps = 1e-6;
  c.rel_pose_adaln_norm_affine = false;
  c.rel_pose_qk_norm = false;
  c.rel_pose_activation = "gelu_erf";
  c.rel_pose_modulation_act = "silu";
  c.rel_pose_pose_branch_hidden = 1024;
  c.pose_encoding = "absT_quaR_FoV: translation (3), quaternion xyzw (4), fov_h, fov_w";

  c.scale_head = {2048, 256, 128, 1};
  c.scale_head_act = "relu";
  c.scale_output = "exp";

  c.dpt_features = 256;
  c.dpt_out_channels = {256, 512, 1024, 1024};
  c.dpt_layers = {4, 11, 17, 23};
  c.dpt_head_features_2 = 32;
  c.dpt_norm_eps = 1e-5;
  c.dpt_frames_chunk_size = 8;
  c.dpt_pos_embed = true;
  c.dpt_pos_embed_ratio = 0.1;
  c.dpt_pos_embed_omega0 = 100;
  c.dpt_upsample = "bilinear, align_corners=True";
  c.point_head = {4, "inv_log", "expp1"};
  c.depth_head = {2, "exp", "expp1"};

  c.keyframe_mode = "fixed";
  c.keyframe_stride = 8;
  c.keyframe_force_first = true;
  c.refresh = 4;
  c.window_size = 48;
  c.streaming_keep_first_frame_anchor = true;
  c.attention_mode_batch = "causal";

  c.num_parameters = 1191159833;
  return c;
}

// The released configuration with the sizes the golden tiny case shrank.
ModelConfig tiny_config() {
  ModelConfig c = ModelConfig::released();
  c.case_name = "tiny";
  c.image_height = 56;
  c.image_width = 70;
  c.vit_embed_dim = 64;
  c.vit_depth = 2;
  c.vit_heads = 2;
  c.vit_head_dim = 32;
  c.vit_mlp_hidden = 256;
  c.embed_dim = 64;
  c.num_heads = 4;
  c.head_dim = 16;
  c.mlp_hidden = 256;
  c.rel_pose_dim = 128;
  c.rel_pose_heads = 4;
  c.rel_pose_head_dim = 32;
  c.rel_pose_pose_branch_hidden = 64;
  c.scale_head = {128, 256, 128, 1};
  c.dpt_features = 32;
  c.dpt_out_channels = {16, 32, 64, 64};
  c.dpt_head_features_2 = 32;
  c.keyframe_stride = 4;
  c.refresh = 3;
  c.window_size = 5;
  c.model_window_size = 5;
  c.num_parameters = -1;
  return c;
}

}  // namespace longstream::weights
