#include "engine/weights/model_config.hpp"

#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>

#include "engine/weights/safetensors.hpp"

namespace longstream::weights {

namespace {

using Json = nlohmann::ordered_json;

[[noreturn]] void fail(const std::string& problem) { throw ConfigError("config: " + problem); }

std::string shown(const Json& v) {
  std::string s = v.dump();
  if (s.size() > 60) s = s.substr(0, 57) + "...";
  return s;
}

// Typed access to the fields of the config object with one-line errors.
class Fields {
 public:
  explicit Fields(const Json& obj) : obj_(obj) {}

  const Json& need(const char* key) const {
    auto it = obj_.find(key);
    if (it == obj_.end()) fail(std::string("missing required field '") + key + "'");
    return *it;
  }
  bool present(const char* key) const { return obj_.contains(key); }

  int64_t integer(const char* key, const Json& v, int64_t min) const {
    int64_t out = 0;
    if (v.is_number_integer()) {
      out = v.get<int64_t>();
    } else if (v.is_number_float() && std::isfinite(v.get<double>()) && v.get<double>() == std::floor(v.get<double>()) &&
               std::fabs(v.get<double>()) < 9e15) {
      out = static_cast<int64_t>(v.get<double>());
    } else {
      fail(std::string("field '") + key + "' must be an integer, got " + shown(v));
    }
    if (out < min)
      fail(std::string("field '") + key + "' must be " + (min > 0 ? "positive" : "non-negative") + ", got " + shown(v));
    return out;
  }
  int int_at_least(const char* key, int64_t min) const {
    int64_t v = integer(key, need(key), min);
    if (v > std::numeric_limits<int>::max()) fail(std::string("field '") + key + "' is too large: " + std::to_string(v));
    return static_cast<int>(v);
  }
  int positive(const char* key) const { return int_at_least(key, 1); }
  int non_negative(const char* key) const { return int_at_least(key, 0); }

  double number(const char* key, bool must_be_positive) const {
    const Json& v = need(key);
    if (!v.is_number() || !std::isfinite(v.get<double>()))
      fail(std::string("field '") + key + "' must be a finite number, got " + shown(v));
    double d = v.get<double>();
    if (must_be_positive && !(d > 0)) fail(std::string("field '") + key + "' must be positive, got " + shown(v));
    return d;
  }
  double positive_number(const char* key) const { return number(key, true); }
  double any_number(const char* key) const { return number(key, false); }

  bool boolean(const char* key) const {
    const Json& v = need(key);
    if (!v.is_boolean()) fail(std::string("field '") + key + "' must be true or false, got " + shown(v));
    return v.get<bool>();
  }
  std::string string(const char* key) const {
    const Json& v = need(key);
    if (!v.is_string()) fail(std::string("field '") + key + "' must be a string, got " + shown(v));
    return v.get<std::string>();
  }
  std::string optional_string(const char* key) const { return present(key) ? string(key) : std::string(); }

  std::vector<int> int_list(const char* key, size_t min_size, int64_t min_value) const {
    const Json& v = need(key);
    if (!v.is_array() || v.size() < min_size)
      fail(std::string("field '") + key + "' must be a list of at least " + std::to_string(min_size) +
           " integers, got " + shown(v));
    std::vector<int> out;
    for (const auto& e : v) {
      int64_t x = integer(key, e, min_value);
      if (x > std::numeric_limits<int>::max()) fail(std::string("field '") + key + "' has a too large entry");
      out.push_back(static_cast<int>(x));
    }
    return out;
  }
  std::vector<std::string> string_list(const char* key) const {
    const Json& v = need(key);
    if (!v.is_array()) fail(std::string("field '") + key + "' must be a list of strings, got " + shown(v));
    std::vector<std::string> out;
    for (const auto& e : v) {
      if (!e.is_string()) fail(std::string("field '") + key + "' must be a list of strings, got " + shown(v));
      out.push_back(e.get<std::string>());
    }
    return out;
  }
  std::array<double, 3> triple(const Json& parent, const char* key, const char* label) const {
    auto it = parent.find(key);
    if (it == parent.end() || !it->is_array() || it->size() != 3)
      fail(std::string("field '") + label + "' must be a list of 3 numbers");
    std::array<double, 3> out{};
    for (size_t i = 0; i < 3; ++i) {
      if (!(*it)[i].is_number()) fail(std::string("field '") + label + "' must be a list of 3 numbers");
      out[i] = (*it)[i].get<double>();
    }
    return out;
  }

 private:
  const Json& obj_;
};

DptOutput parse_dpt_output(const Fields& f, const char* key) {
  const Json& v = f.need(key);
  if (!v.is_object()) fail(std::string("field '") + key + "' must be an object");
  Fields sub(v);
  DptOutput out;
  try {
    out.output_dim = sub.positive("output_dim");
    out.activation = sub.string("activation");
    out.conf_activation = sub.string("conf_activation");
  } catch (const ConfigError& e) {
    // Re-label the nested field ("config: field 'output_dim'" -> "point_head.output_dim").
    std::string msg = e.what();
    for (const char* inner : {"output_dim", "activation", "conf_activation"}) {
      std::string from = std::string("'") + inner + "'";
      if (auto pos = msg.find(from); pos != std::string::npos) {
        msg.replace(pos, from.size(), std::string("'") + key + "." + inner + "'");
        break;
      }
    }
    throw ConfigError(msg);
  }
  return out;
}

void require(bool ok, const std::string& problem) {
  if (!ok) fail(problem);
}

void check_consistency(const ModelConfig& c, const Fields& f, const Json& obj) {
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
  (void)obj;
}

}  // namespace

ModelConfig ModelConfig::parse(const std::string& json_text) {
  Json obj;
  try {
    obj = Json::parse(json_text);
  } catch (const nlohmann::json::exception& e) {
    std::string msg = e.what();
    for (char& ch : msg)
      if (ch == '\n' || ch == '\r') ch = ' ';
    fail("not valid JSON: " + msg);
  }
  if (!obj.is_object()) fail("not a JSON object");
  Fields f(obj);
  ModelConfig c;
  c.case_name = f.optional_string("case");
  c.image_height = f.positive("image_height");
  c.image_width = f.positive("image_width");
  c.num_frames = f.present("num_frames") ? f.non_negative("num_frames") : 0;
  c.patch_size = f.positive("patch_size");
  c.pos_embed_img_size = f.positive("pos_embed_img_size");
  c.pos_embed_grid = f.positive("pos_embed_grid");
  {
    const Json& norm = f.need("image_normalization");
    if (!norm.is_object()) fail("field 'image_normalization' must be an object with mean and std");
    c.image_normalization.mean = f.triple(norm, "mean", "image_normalization.mean");
    c.image_normalization.std = f.triple(norm, "std", "image_normalization.std");
  }

  c.vit_embed_dim = f.positive("vit_embed_dim");
  c.vit_depth = f.positive("vit_depth");
  c.vit_heads = f.positive("vit_heads");
  c.vit_head_dim = f.positive("vit_head_dim");
  c.vit_mlp_ratio = f.positive_number("vit_mlp_ratio");
  c.vit_mlp_hidden = f.positive("vit_mlp_hidden");
  c.vit_qkv_bias = f.boolean("vit_qkv_bias");
  c.vit_qk_norm = f.boolean("vit_qk_norm");
  c.vit_layerscale = f.boolean("vit_layerscale");
  c.vit_ffn = f.string("vit_ffn");
  c.vit_activation = f.string("vit_activation");
  c.vit_layer_norm_eps = f.positive_number("vit_layer_norm_eps");
  c.vit_block_norm_eps = f.positive_number("vit_block_norm_eps");
  c.vit_interpolate_antialias = f.boolean("vit_interpolate_antialias");
  c.vit_interpolate_offset = f.any_number("vit_interpolate_offset");
  c.num_register_tokens = f.non_negative("num_register_tokens");
  c.vit_cls_token = f.boolean("vit_cls_token");

  c.embed_dim = f.positive("embed_dim");
  c.depth = f.positive("depth");
  c.num_heads = f.positive("num_heads");
  c.head_dim = f.positive("head_dim");
  c.mlp_ratio = f.positive_number("mlp_ratio");
  c.mlp_hidden = f.positive("mlp_hidden");
  c.aa_order = f.string_list("aa_order");
  c.aa_block_size = f.positive("aa_block_size");
  c.qkv_bias = f.boolean("qkv_bias");
  c.proj_bias = f.boolean("proj_bias");
  c.ffn_bias = f.boolean("ffn_bias");
  c.qk_norm = f.boolean("qk_norm");
  c.aggregator_activation = f.string("aggregator_activation");
  c.aggregator_block_norm_eps = f.positive_number("aggregator_block_norm_eps");
  c.aggregator_qk_norm_eps = f.positive_number("aggregator_qk_norm_eps");
  c.rope = f.string("rope");
  c.rope_freq = f.positive_number("rope_freq");

  c.use_role_embedding = f.boolean("use_role_embedding");
  c.enable_scale_token = f.boolean("enable_scale_token");
  c.disable_keyframe_distinction = f.boolean("disable_keyframe_distinction");
  c.use_segment_mask = f.boolean("use_segment_mask");
  c.enable_camera_head = f.boolean("enable_camera_head");
  c.use_3d_rope = f.boolean("use_3d_rope");
  c.model_window_size = f.positive("model_window_size");

  c.rel_pose_dim = f.positive("rel_pose_dim");
  c.rel_pose_trunk_depth = f.positive("rel_pose_trunk_depth");
  c.rel_pose_heads = f.positive("rel_pose_heads");
  c.rel_pose_head_dim = f.positive("rel_pose_head_dim");
  c.rel_pose_mlp_ratio = f.positive_number("rel_pose_mlp_ratio");
  c.rel_pose_iterations = f.positive("rel_pose_iterations");
  c.rel_pose_mode = f.string("rel_pose_mode");
  c.rel_pose_trans_act = f.string("rel_pose_trans_act");
  c.rel_pose_quat_act = f.string("rel_pose_quat_act");
  c.rel_pose_fl_act = f.string("rel_pose_fl_act");
  c.rel_pose_use_kf_role_embed = f.boolean("rel_pose_use_kf_role_embed");
  c.rel_pose_use_pair_cross_attn = f.boolean("rel_pose_use_pair_cross_attn");
  c.rel_pose_use_precat = f.boolean("rel_pose_use_precat");
  c.rel_pose_use_global_scale = f.boolean("rel_pose_use_global_scale");
  c.rel_pose_detach_reference = f.boolean("rel_pose_detach_reference");
  c.rel_pose_block_norm_eps = f.positive_number("rel_pose_block_norm_eps");
  c.rel_pose_token_norm_eps = f.positive_number("rel_pose_token_norm_eps");
  c.rel_pose_trunk_norm_eps = f.positive_number("rel_pose_trunk_norm_eps");
  c.rel_pose_adaln_norm_eps = f.positive_number("rel_pose_adaln_norm_eps");
  c.rel_pose_adaln_norm_affine = f.boolean("rel_pose_adaln_norm_affine");
  c.rel_pose_qk_norm = f.boolean("rel_pose_qk_norm");
  c.rel_pose_activation = f.string("rel_pose_activation");
  c.rel_pose_modulation_act = f.string("rel_pose_modulation_act");
  c.rel_pose_pose_branch_hidden = f.positive("rel_pose_pose_branch_hidden");

  c.scale_head = f.int_list("scale_head", 2, 1);
  c.scale_head_act = f.string("scale_head_act");
  c.scale_output = f.string("scale_output");

  c.dpt_features = f.positive("dpt_features");
  c.dpt_out_channels = f.int_list("dpt_out_channels", 1, 1);
  c.dpt_layers = f.int_list("dpt_layers", 1, 0);
  c.dpt_head_features_2 = f.positive("dpt_head_features_2");
  c.dpt_norm_eps = f.positive_number("dpt_norm_eps");
  c.dpt_frames_chunk_size = f.positive("dpt_frames_chunk_size");
  c.dpt_pos_embed = f.boolean("dpt_pos_embed");
  c.dpt_pos_embed_ratio = f.any_number("dpt_pos_embed_ratio");
  c.dpt_pos_embed_omega0 = f.positive_number("dpt_pos_embed_omega0");
  c.point_head = parse_dpt_output(f, "point_head");
  c.depth_head = parse_dpt_output(f, "depth_head");

  c.keyframe_mode = f.string("keyframe_mode");
  c.keyframe_stride = f.positive("keyframe_stride");
  c.keyframe_force_first = f.boolean("keyframe_force_first");
  c.refresh = f.positive("refresh");
  c.window_size = f.positive("window_size");
  c.streaming_keep_first_frame_anchor = f.boolean("streaming_keep_first_frame_anchor");
  c.attention_mode_batch = f.string("attention_mode_batch");

  if (f.present("weight_seed")) c.weight_seed = f.integer("weight_seed", f.need("weight_seed"), 0);
  if (f.present("weight_init")) c.weight_init_json = f.need("weight_init").dump();
  if (f.present("num_parameters")) c.num_parameters = f.integer("num_parameters", f.need("num_parameters"), 0);
  c.vit_block = f.optional_string("vit_block");
  c.vit_pos_embed_interpolation = f.optional_string("vit_pos_embed_interpolation");
  c.rope_positions = f.optional_string("rope_positions");
  c.pose_encoding = f.optional_string("pose_encoding");
  c.dpt_upsample = f.optional_string("dpt_upsample");

  check_consistency(c, f, obj);
  return c;
}

std::string ModelConfig::to_json() const {
  const ModelConfig& c = *this;
  Json j = Json::object();
  if (!c.case_name.empty()) j["case"] = c.case_name;
  j["image_height"] = c.image_height;
  j["image_width"] = c.image_width;
  if (c.num_frames > 0) j["num_frames"] = c.num_frames;
  j["patch_size"] = c.patch_size;
  j["patch_grid"] = {c.patch_grid_h(), c.patch_grid_w()};
  j["num_patches"] = c.num_patches();
  j["pos_embed_img_size"] = c.pos_embed_img_size;
  j["pos_embed_grid"] = c.pos_embed_grid;
  j["vit_embed_dim"] = c.vit_embed_dim;
  j["vit_depth"] = c.vit_depth;
  j["vit_heads"] = c.vit_heads;
  j["vit_head_dim"] = c.vit_head_dim;
  j["vit_mlp_ratio"] = c.vit_mlp_ratio;
  j["vit_mlp_hidden"] = c.vit_mlp_hidden;
  j["vit_qkv_bias"] = c.vit_qkv_bias;
  j["vit_qk_norm"] = c.vit_qk_norm;
  j["vit_layerscale"] = c.vit_layerscale;
  j["vit_ffn"] = c.vit_ffn;
  j["vit_activation"] = c.vit_activation;
  if (!c.vit_block.empty()) j["vit_block"] = c.vit_block;
  j["vit_layer_norm_eps"] = c.vit_layer_norm_eps;
  j["vit_block_norm_eps"] = c.vit_block_norm_eps;
  j["vit_interpolate_antialias"] = c.vit_interpolate_antialias;
  j["vit_interpolate_offset"] = c.vit_interpolate_offset;
  if (!c.vit_pos_embed_interpolation.empty()) j["vit_pos_embed_interpolation"] = c.vit_pos_embed_interpolation;
  j["num_register_tokens"] = c.num_register_tokens;
  j["vit_cls_token"] = c.vit_cls_token;
  j["image_normalization"] = {{"mean", c.image_normalization.mean}, {"std", c.image_normalization.std}};
  j["embed_dim"] = c.embed_dim;
  j["depth"] = c.depth;
  j["num_heads"] = c.num_heads;
  j["head_dim"] = c.head_dim;
  j["mlp_ratio"] = c.mlp_ratio;
  j["mlp_hidden"] = c.mlp_hidden;
  j["aa_order"] = c.aa_order;
  j["aa_block_size"] = c.aa_block_size;
  j["qkv_bias"] = c.qkv_bias;
  j["proj_bias"] = c.proj_bias;
  j["ffn_bias"] = c.ffn_bias;
  j["qk_norm"] = c.qk_norm;
  j["aggregator_activation"] = c.aggregator_activation;
  j["aggregator_block_norm_eps"] = c.aggregator_block_norm_eps;
  j["aggregator_qk_norm_eps"] = c.aggregator_qk_norm_eps;
  j["rope"] = c.rope;
  j["rope_freq"] = c.rope_freq;
  if (!c.rope_positions.empty()) j["rope_positions"] = c.rope_positions;
  j["tokens_per_frame"] = c.tokens_per_frame();
  {
    Json layout = Json::array();
    layout.push_back("camera(1)");
    layout.push_back("register(" + std::to_string(c.num_register_tokens) + ")");
    if (c.enable_scale_token) layout.push_back("scale(1)");
    layout.push_back("patch(" + std::to_string(c.num_patches()) + ")");
    j["token_layout"] = layout;
  }
  j["patch_start_idx"] = c.patch_start_idx();
  j["use_role_embedding"] = c.use_role_embedding;
  j["enable_scale_token"] = c.enable_scale_token;
  j["disable_keyframe_distinction"] = c.disable_keyframe_distinction;
  j["use_segment_mask"] = c.use_segment_mask;
  j["enable_camera_head"] = c.enable_camera_head;
  j["use_3d_rope"] = c.use_3d_rope;
  j["model_window_size"] = c.model_window_size;
  j["rel_pose_dim"] = c.rel_pose_dim;
  j["rel_pose_trunk_depth"] = c.rel_pose_trunk_depth;
  j["rel_pose_heads"] = c.rel_pose_heads;
  j["rel_pose_head_dim"] = c.rel_pose_head_dim;
  j["rel_pose_mlp_ratio"] = c.rel_pose_mlp_ratio;
  j["rel_pose_iterations"] = c.rel_pose_iterations;
  j["rel_pose_mode"] = c.rel_pose_mode;
  j["rel_pose_trans_act"] = c.rel_pose_trans_act;
  j["rel_pose_quat_act"] = c.rel_pose_quat_act;
  j["rel_pose_fl_act"] = c.rel_pose_fl_act;
  j["rel_pose_use_kf_role_embed"] = c.rel_pose_use_kf_role_embed;
  j["rel_pose_use_pair_cross_attn"] = c.rel_pose_use_pair_cross_attn;
  j["rel_pose_use_precat"] = c.rel_pose_use_precat;
  j["rel_pose_use_global_scale"] = c.rel_pose_use_global_scale;
  j["rel_pose_detach_reference"] = c.rel_pose_detach_reference;
  j["rel_pose_block_norm_eps"] = c.rel_pose_block_norm_eps;
  j["rel_pose_token_norm_eps"] = c.rel_pose_token_norm_eps;
  j["rel_pose_trunk_norm_eps"] = c.rel_pose_trunk_norm_eps;
  j["rel_pose_adaln_norm_eps"] = c.rel_pose_adaln_norm_eps;
  j["rel_pose_adaln_norm_affine"] = c.rel_pose_adaln_norm_affine;
  j["rel_pose_qk_norm"] = c.rel_pose_qk_norm;
  j["rel_pose_activation"] = c.rel_pose_activation;
  j["rel_pose_modulation_act"] = c.rel_pose_modulation_act;
  j["rel_pose_pose_branch_hidden"] = c.rel_pose_pose_branch_hidden;
  if (!c.pose_encoding.empty()) j["pose_encoding"] = c.pose_encoding;
  j["scale_head"] = c.scale_head;
  j["scale_head_act"] = c.scale_head_act;
  j["scale_output"] = c.scale_output;
  j["dpt_features"] = c.dpt_features;
  j["dpt_out_channels"] = c.dpt_out_channels;
  j["dpt_layers"] = c.dpt_layers;
  j["dpt_head_features_2"] = c.dpt_head_features_2;
  j["dpt_norm_eps"] = c.dpt_norm_eps;
  j["dpt_frames_chunk_size"] = c.dpt_frames_chunk_size;
  j["dpt_pos_embed"] = c.dpt_pos_embed;
  j["dpt_pos_embed_ratio"] = c.dpt_pos_embed_ratio;
  j["dpt_pos_embed_omega0"] = c.dpt_pos_embed_omega0;
  if (!c.dpt_upsample.empty()) j["dpt_upsample"] = c.dpt_upsample;
  auto head = [](const DptOutput& h) {
    return Json{{"output_dim", h.output_dim}, {"activation", h.activation}, {"conf_activation", h.conf_activation}};
  };
  j["point_head"] = head(c.point_head);
  j["depth_head"] = head(c.depth_head);
  j["keyframe_mode"] = c.keyframe_mode;
  j["keyframe_stride"] = c.keyframe_stride;
  j["keyframe_force_first"] = c.keyframe_force_first;
  j["refresh"] = c.refresh;
  j["window_size"] = c.window_size;
  j["streaming_keep_first_frame_anchor"] = c.streaming_keep_first_frame_anchor;
  j["attention_mode_batch"] = c.attention_mode_batch;
  if (c.weight_seed >= 0) j["weight_seed"] = c.weight_seed;
  if (!c.weight_init_json.empty()) j["weight_init"] = Json::parse(c.weight_init_json);
  if (c.num_parameters >= 0) j["num_parameters"] = c.num_parameters;
  return j.dump();
}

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
