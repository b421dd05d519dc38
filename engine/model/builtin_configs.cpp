#include "engine/model/builtin_configs.hpp"

#include <fstream>
#include <sstream>
#include <stdexcept>

namespace longstream::model {

namespace {

weights::ModelConfig tiny() {
  weights::ModelConfig c = weights::ModelConfig::released();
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

}  // namespace

weights::ModelConfig builtin_config(const std::string& name) {
  if (name == "released") return weights::ModelConfig::released();
  if (name == "tiny") return tiny();
  std::ifstream in(name);
  if (!in) throw std::invalid_argument("model config '" + name + "' is neither 'released', 'tiny' nor a readable JSON file");
  std::stringstream text;
  text << in.rdbuf();
  return weights::ModelConfig::parse(text.str());
}

}  // namespace longstream::model
