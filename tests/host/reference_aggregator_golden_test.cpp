// Reference ops composed into the tiny aggregator and the frame-0 heads (scale, rel pose),
// against the golden trace. Frame 0 of a block-causal batch attends to itself only, so
// its whole path can be recomputed from frame 0's tokens.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "engine/tables/rope_tables.hpp"
#include "tests/host/reference_golden.hpp"
#include "tests/support/compare.hpp"

namespace longstream {
namespace {

using reference::Tensor;
using reference::View;
using testing::tiny_trace;
using testing::tiny_weight;

constexpr size_t kC = 64, kP = 26;

testing::CompareResult check(View actual, const std::vector<float>& ref, const std::string& label) {
  const testing::CompareResult r = testing::compare(actual, ref);
  EXPECT_TRUE(r.ok()) << r.describe(label);
  return r;
}

TEST(ReferenceAggregatorGolden, TokenAssembly) {
  const std::vector<float> camera = tiny_weight("aggregator.camera_token_norm");
  const std::vector<float> registers = tiny_weight("aggregator.register_token_norm");
  const std::vector<float> scale = tiny_weight("scale_token");
  const std::vector<float> patches = tiny_trace("vit_x_norm_patchtokens");
  const View parts[] = {camera, registers, scale, patches};
  const Tensor tokens = reference::concat_rows(parts, kC);
  EXPECT_EQ(tokens, tiny_trace("aggregator_tokens_in"));
}

TEST(ReferenceAggregatorGolden, AllLayersOfFrameZero) {
  reference::TransformerBlockConfig cfg;
  cfg.channels = kC;
  cfg.heads = 4;
  cfg.head_dim = 16;
  cfg.mlp_hidden = 256;
  cfg.norm_eps = 1e-5f;
  cfg.qk_norm_eps = 1e-5f;
  cfg.rope = true;
  cfg.rope_freq = 100.0f;
  const std::vector<int32_t> pos = tables::rope_positions(4, 5, 6);
  std::vector<int32_t> py, px;
  for (size_t t = 0; t < kP; ++t) {
    py.push_back(pos[2 * t]);
    px.push_back(pos[2 * t + 1]);
  }
  reference::AttentionMask causal;  // frame 0 of the batch: sees frame 0
  causal.kind = reference::MaskKind::block_causal;
  causal.tokens_per_frame = kP;

  Tensor x = tiny_trace("aggregator_tokens_in");
  double worst = 0;
  for (size_t layer = 0; layer < 24; ++layer) {
    testing::BlockWeightStore store;
    const std::string l = std::to_string(layer);
    const auto frame = testing::load_block(store, "aggregator.frame_blocks." + l + ".", true);
    const auto global = testing::load_block(store, "aggregator.global_blocks." + l + ".", true);
    const Tensor f = reference::transformer_block(x, kP, frame, cfg, py, px);
    const Tensor g = reference::transformer_block(f, kP, global, cfg, py, px, causal);
    Tensor z(kP * 2 * kC);
    for (size_t t = 0; t < kP; ++t)
      for (size_t c = 0; c < kC; ++c) {
        z[t * 2 * kC + c] = f[t * kC + c];
        z[t * 2 * kC + kC + c] = g[t * kC + c];
      }
    const std::string name = std::string("aggregator_layer") + (layer < 10 ? "0" : "") + l + "_out";
    worst = std::max(worst, check(z, tiny_trace(name), name).max_rel_err);
    x = g;  // chained: every layer runs on the reference's own output
  }
  std::printf("[reference] aggregator layers 0-23 (chained): worst max-rel err %.3g\n", worst);
}

TEST(ReferenceAggregatorGolden, ScaleHead) {
  const std::vector<float> f = tiny_trace("scale_token_features_mean");
  Tensor h = reference::relu(reference::linear(f, tiny_weight("scale_head.0.weight"), tiny_weight("scale_head.0.bias"), 1, 128, 256));
  h = reference::relu(reference::linear(h, tiny_weight("scale_head.2.weight"), tiny_weight("scale_head.2.bias"), 1, 256, 128));
  const Tensor logit = reference::linear(h, tiny_weight("scale_head.4.weight"), tiny_weight("scale_head.4.bias"), 1, 128, 1);
  check(reference::exp_act(logit), testing::golden_file("tiny_io.safetensors").to_f32("full/predicted_scale_factor"),
        "predicted_scale_factor");
  // The mean over frames of token 5 of layer 23 is the head input; frame 0's feature is
  // one of its terms (the other frames are not traced).
  const std::vector<float> layer23 = tiny_trace("aggregator_layer23_out");
  check(reference::slice_rows(layer23, 128, 5, 1), tiny_trace("scale_token_feature_frame0"), "scale_token_feature_frame0");
}

TEST(ReferenceAggregatorGolden, RelPoseHeadFrameZero) {
  const size_t d = 128;
  const std::vector<float> layer23 = tiny_trace("aggregator_layer23_out");
  const Tensor g = reference::layer_norm(reference::slice_rows(layer23, d, 0, 1), 1, d,
                                         tiny_weight("rel_pose_head.token_norm.weight"),
                                         tiny_weight("rel_pose_head.token_norm.bias"), 1e-5f);
  check(g, tiny_trace("rel_pose_token_norm"), "rel_pose_token_norm");

  testing::BlockWeightStore store;
  std::vector<reference::TransformerBlockWeights> trunk;
  for (int b = 0; b < 4; ++b)
    trunk.push_back(testing::load_block(store, "rel_pose_head.trunk." + std::to_string(b) + ".", false));
  reference::TransformerBlockConfig cfg;
  cfg.channels = d;
  cfg.heads = 4;
  cfg.head_dim = 32;
  cfg.mlp_hidden = 512;
  cfg.norm_eps = 1e-5f;
  const View w_embed = store.load("rel_pose_head.embed_pose.weight");
  const View b_embed = store.load("rel_pose_head.embed_pose.bias");
  const View w_mod = store.load("rel_pose_head.poseLN_modulation.1.weight");
  const View b_mod = store.load("rel_pose_head.poseLN_modulation.1.bias");

  Tensor p_raw = tiny_weight("rel_pose_head.empty_pose_tokens");
  for (int it = 0; it < 4; ++it) {
    const Tensor m = reference::linear(p_raw, w_embed, b_embed, 1, 9, d);
    Tensor y = reference::adaln_modulate(g, m, w_mod, b_mod, 1, d);
    for (const auto& block : trunk) y = reference::transformer_block(y, 1, block, cfg, {}, {});
    const Tensor t = reference::layer_norm(y, 1, d, tiny_weight("rel_pose_head.trunk_norm.weight"),
                                           tiny_weight("rel_pose_head.trunk_norm.bias"), 1e-5f);
    const Tensor delta = reference::mlp(t, 1, d, tiny_weight("rel_pose_head.pose_branch.fc1.weight"),
                                        tiny_weight("rel_pose_head.pose_branch.fc1.bias"), 64,
                                        tiny_weight("rel_pose_head.pose_branch.fc2.weight"),
                                        tiny_weight("rel_pose_head.pose_branch.fc2.bias"), 9);
    p_raw = it == 0 ? delta : reference::add(p_raw, delta);
    Tensor act = reference::normalize_quaternions(p_raw, 1, 9);
    const Tensor fov = reference::relu(View(act).subspan(7, 2));
    act[7] = fov[0];
    act[8] = fov[1];
    const std::string name = "rel_pose_iter" + std::to_string(it);
    const testing::CompareResult r = check(act, tiny_trace(name), name);
    std::printf("[reference] %s max abs err %.3g\n", name.c_str(), r.max_abs_err);
  }
}

}  // namespace
}  // namespace longstream
