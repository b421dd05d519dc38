// Reference ops composed into the tiny DINOv2 encoder, against the frame-0 golden trace.
#include <gtest/gtest.h>

#include <cstdio>

#include "engine/tables/pos_embed_resize.hpp"
#include "tests/host/reference_golden.hpp"
#include "tests/support/compare.hpp"

namespace longstream {
namespace {

using reference::Tensor;
using reference::View;
using testing::tiny_trace;
using testing::tiny_weight;

constexpr size_t kC = 64, kPatches = 20;

// Reports the relative error (logged) and checks the golden tolerance.
void expect_golden(View actual, const std::string& trace_name) {
  const std::vector<float> ref = tiny_trace(trace_name);
  const testing::CompareResult r = testing::compare(actual, ref);
  std::printf("[reference] %-32s max abs err %.3g (rel to max %.3g)\n", trace_name.c_str(),
              r.max_abs_err, r.max_rel_err);
  EXPECT_TRUE(r.ok()) << r.describe(trace_name);
}

reference::TransformerBlockConfig vit_config() {
  reference::TransformerBlockConfig cfg;
  cfg.channels = kC;
  cfg.heads = 2;
  cfg.head_dim = 32;
  cfg.mlp_hidden = 256;
  cfg.norm_eps = 1e-6f;
  return cfg;
}

TEST(ReferenceVitGolden, ImageNormalisation) {
  const std::vector<float> images = testing::golden_file("tiny_io.safetensors").to_f32("images");
  const View frame0(images.data(), 3 * 56 * 70);
  const Tensor mean = {0.485f, 0.456f, 0.406f}, stddev = {0.229f, 0.224f, 0.225f};
  expect_golden(reference::channel_normalize(frame0, 3, 56 * 70, mean, stddev), "image_normalized");
}

TEST(ReferenceVitGolden, PatchifyConv) {
  const std::vector<float> image = tiny_trace("image_normalized");
  const reference::FeatureMap map = reference::conv2d(
      image, {3, 56, 70}, tiny_weight("aggregator.patch_embed.patch_embed.proj.weight"), kC, 14, 14,
      tiny_weight("aggregator.patch_embed.patch_embed.proj.bias"), 14, 0);
  ASSERT_EQ(map.shape.height * map.shape.width, kPatches);
  expect_golden(reference::transpose(map.data, kC, kPatches), "vit_patch_conv_tokens");
}

TEST(ReferenceVitGolden, TokensWithPositionalTable) {
  const std::vector<float> table = tables::interpolate_pos_embed(
      tiny_weight("aggregator.patch_embed.pos_embed"), 37, kC, 4, 5);
  const std::vector<float> cls = tiny_weight("aggregator.patch_embed.cls_token");
  const std::vector<float> registers = tiny_weight("aggregator.patch_embed.register_tokens");
  const std::vector<float> patches = tiny_trace("vit_patch_conv_tokens");
  const Tensor cls_row = reference::add(cls, View(table).first(kC));
  const Tensor patch_rows = reference::add(patches, View(table).subspan(kC));
  const View parts[] = {cls_row, registers, patch_rows};
  expect_golden(reference::concat_rows(parts, kC), "vit_tokens_in");
}

TEST(ReferenceVitGolden, BlocksAndFinalNorm) {
  testing::BlockWeightStore store;
  const auto b0 = testing::load_block(store, "aggregator.patch_embed.blocks.0.", false);
  const auto b1 = testing::load_block(store, "aggregator.patch_embed.blocks.1.", false);
  const std::vector<float> in = tiny_trace("vit_tokens_in");
  const Tensor out0 = reference::transformer_block(in, 25, b0, vit_config(), {}, {});
  expect_golden(out0, "vit_block0_out");
  const Tensor out1 = reference::transformer_block(tiny_trace("vit_block0_out"), 25, b1, vit_config(), {}, {});
  expect_golden(out1, "vit_block1_out");
  const Tensor chained = reference::transformer_block(out0, 25, b1, vit_config(), {}, {});
  expect_golden(chained, "vit_block1_out");
  const Tensor normed = reference::layer_norm(chained, 25, kC, tiny_weight("aggregator.patch_embed.norm.weight"),
                                              tiny_weight("aggregator.patch_embed.norm.bias"), 1e-6f);
  expect_golden(reference::slice_rows(normed, kC, 5, kPatches), "vit_x_norm_patchtokens");
}

}  // namespace
}  // namespace longstream
