// Reference ops composed into the tiny DPT heads (spec §7), against the frame-0 trace.
#include <gtest/gtest.h>

#include <cstdio>

#include "engine/tables/uv_pos_embed.hpp"
#include "tests/host/reference_golden.hpp"
#include "tests/support/compare.hpp"

namespace longstream {
namespace {

using reference::FeatureMap;
using reference::Tensor;
using reference::View;
using testing::tiny_trace;
using testing::tiny_weight;

constexpr size_t kRows = 4, kCols = 5, kPatches = 20, kFeatures = 32;
constexpr double kAspect = 70.0 / 56.0;
const size_t kOutChannels[4] = {16, 32, 64, 64};
const char* const kTapLayers[4] = {"04", "11", "17", "23"};

void expect_golden(View actual, const std::string& trace_name) {
  const std::vector<float> ref = tiny_trace(trace_name);
  const testing::CompareResult r = testing::compare(actual, ref);
  std::printf("[reference] %-30s max abs err %.3g (rel to max %.3g)\n", trace_name.c_str(),
              r.max_abs_err, r.max_rel_err);
  EXPECT_TRUE(r.ok()) << r.describe(trace_name);
}

FeatureMap golden_map(const std::string& name, reference::MapShape shape) {
  FeatureMap m{tiny_trace(name), shape};
  EXPECT_EQ(m.data.size(), shape.numel()) << name;
  return m;
}

reference::FusionBlockWeights fusion_weights(testing::BlockWeightStore& s, const std::string& head, int k) {
  const std::string p = head + ".scratch.refinenet" + std::to_string(k) + ".";
  reference::FusionBlockWeights w;
  if (k != 4) {  // refinenet4 has no first residual unit
    w.rcu1_conv1_weight = s.load(p + "resConfUnit1.conv1.weight");
    w.rcu1_conv1_bias = s.load(p + "resConfUnit1.conv1.bias");
    w.rcu1_conv2_weight = s.load(p + "resConfUnit1.conv2.weight");
    w.rcu1_conv2_bias = s.load(p + "resConfUnit1.conv2.bias");
  }
  w.rcu2_conv1_weight = s.load(p + "resConfUnit2.conv1.weight");
  w.rcu2_conv1_bias = s.load(p + "resConfUnit2.conv1.bias");
  w.rcu2_conv2_weight = s.load(p + "resConfUnit2.conv2.weight");
  w.rcu2_conv2_bias = s.load(p + "resConfUnit2.conv2.bias");
  w.out_conv_weight = s.load(p + "out_conv.weight");
  w.out_conv_bias = s.load(p + "out_conv.bias");
  return w;
}

// The whole head from the four aggregator taps; when `trace` the intermediate results of
// the depth head are checked against the golden trace as they are produced.
FeatureMap run_head(const std::string& head, size_t out_dim, bool trace) {
  testing::BlockWeightStore s;
  const auto w = [&](const std::string& name) { return s.load(head + "." + name); };
  FeatureMap resized[4], rn[4];
  for (size_t i = 0; i < 4; ++i) {
    const std::string k = std::to_string(i);
    const std::vector<float> z = tiny_trace(std::string("aggregator_layer") + kTapLayers[i] + "_out");
    const Tensor normed = reference::layer_norm(reference::slice_rows(z, 128, 6, kPatches), kPatches, 128,
                                                w("norm.weight"), w("norm.bias"), 1e-5f);
    const FeatureMap proj = reference::conv2d(reference::transpose(normed, kPatches, 128), {128, kRows, kCols},
                                              w("projects." + k + ".weight"), kOutChannels[i], 1, 1,
                                              w("projects." + k + ".bias"), 1, 0);
    if (trace) expect_golden(proj.data, "depth_head/project" + k + "_out");
    FeatureMap in = proj;
    in.data = reference::add(proj.data, tables::uv_pos_embed_scaled(kOutChannels[i], kRows, kCols, kAspect));
    if (trace) expect_golden(in.data, "depth_head/resize" + k + "_in");
    const size_t oc = kOutChannels[i];
    if (i == 0) resized[i] = reference::conv_transpose2d(in.data, in.shape, w("resize_layers.0.weight"), oc, 4, w("resize_layers.0.bias"), 4);
    if (i == 1) resized[i] = reference::conv_transpose2d(in.data, in.shape, w("resize_layers.1.weight"), oc, 2, w("resize_layers.1.bias"), 2);
    if (i == 2) resized[i] = in;
    if (i == 3) resized[i] = reference::conv2d(in.data, in.shape, w("resize_layers.3.weight"), oc, 3, 3, w("resize_layers.3.bias"), 2, 1);
    if (trace) expect_golden(resized[i].data, "depth_head/resize" + k + "_out");
    rn[i] = reference::conv2d(resized[i].data, resized[i].shape, w("scratch.layer" + std::to_string(i + 1) + "_rn.weight"),
                              kFeatures, 3, 3, {}, 1, 1);
    if (trace) expect_golden(rn[i].data, "depth_head/layer" + std::to_string(i + 1) + "_rn_out");
  }
  FeatureMap path = reference::fusion_block(rn[3], nullptr, fusion_weights(s, head, 4), rn[2].shape.height, rn[2].shape.width);
  if (trace) expect_golden(path.data, "depth_head/refinenet4_out");
  path = reference::fusion_block(path, &rn[2], fusion_weights(s, head, 3), rn[1].shape.height, rn[1].shape.width);
  if (trace) expect_golden(path.data, "depth_head/refinenet3_out");
  path = reference::fusion_block(path, &rn[1], fusion_weights(s, head, 2), rn[0].shape.height, rn[0].shape.width);
  if (trace) expect_golden(path.data, "depth_head/refinenet2_out");
  path = reference::fusion_block(path, &rn[0], fusion_weights(s, head, 1), 2 * rn[0].shape.height, 2 * rn[0].shape.width);
  if (trace) expect_golden(path.data, "depth_head/refinenet1_out");

  const FeatureMap o1 = reference::conv2d(path.data, path.shape, w("scratch.output_conv1.weight"), kFeatures / 2, 3, 3,
                                          w("scratch.output_conv1.bias"), 1, 1);
  if (trace) expect_golden(o1.data, "depth_head/output_conv1_out");
  FeatureMap up = reference::bilinear_align_corners(o1.data, o1.shape, 56, 70);
  up.data = reference::add(up.data, tables::uv_pos_embed_scaled(kFeatures / 2, 56, 70, kAspect));
  if (trace) expect_golden(up.data, "depth_head/output_conv2_in");
  const FeatureMap h = reference::conv2d(up.data, up.shape, w("scratch.output_conv2.0.weight"), 32, 3, 3,
                                         w("scratch.output_conv2.0.bias"), 1, 1);
  return reference::conv2d(reference::relu(h.data), h.shape, w("scratch.output_conv2.2.weight"), out_dim, 1, 1,
                           w("scratch.output_conv2.2.bias"), 1, 0);
}

TEST(ReferenceDptGolden, DepthHeadStageByStageFromGoldenInputs) {
  // Each stage from the golden output of the stage before it.
  testing::BlockWeightStore s;
  const std::string head = "depth_head";
  const auto w = [&](const std::string& name) { return s.load(head + "." + name); };
  const FeatureMap in0 = golden_map("depth_head/resize0_in", {16, 4, 5});
  expect_golden(reference::conv_transpose2d(in0.data, in0.shape, w("resize_layers.0.weight"), 16, 4,
                                            w("resize_layers.0.bias"), 4).data, "depth_head/resize0_out");
  const FeatureMap in3 = golden_map("depth_head/resize3_in", {64, 4, 5});
  expect_golden(reference::conv2d(in3.data, in3.shape, w("resize_layers.3.weight"), 64, 3, 3,
                                  w("resize_layers.3.bias"), 2, 1).data, "depth_head/resize3_out");
  const FeatureMap r0 = golden_map("depth_head/resize0_out", {16, 16, 20});
  expect_golden(reference::conv2d(r0.data, r0.shape, w("scratch.layer1_rn.weight"), kFeatures, 3, 3, {}, 1, 1).data,
                "depth_head/layer1_rn_out");
  const FeatureMap l4 = golden_map("depth_head/layer4_rn_out", {32, 2, 3});
  expect_golden(reference::fusion_block(l4, nullptr, fusion_weights(s, head, 4), 4, 5).data, "depth_head/refinenet4_out");
  const FeatureMap p4 = golden_map("depth_head/refinenet4_out", {32, 4, 5});
  const FeatureMap l3 = golden_map("depth_head/layer3_rn_out", {32, 4, 5});
  expect_golden(reference::fusion_block(p4, &l3, fusion_weights(s, head, 3), 8, 10).data, "depth_head/refinenet3_out");
  const FeatureMap p2 = golden_map("depth_head/refinenet2_out", {32, 16, 20});
  const FeatureMap l1 = golden_map("depth_head/layer1_rn_out", {32, 16, 20});
  expect_golden(reference::fusion_block(p2, &l1, fusion_weights(s, head, 1), 32, 40).data, "depth_head/refinenet1_out");
}

TEST(ReferenceDptGolden, DepthHeadEndToEndWithActivations) {
  const FeatureMap pre = run_head("depth_head", 2, true);
  expect_golden(pre.data, "depth_head/preactivation");
  const auto& io = testing::golden_file("tiny_io.safetensors");
  const float scale = io.to_f32("full/predicted_scale_factor")[0];
  const size_t plane = 56 * 70;
  Tensor depth = reference::exp_act(View(pre.data).first(plane));
  for (float& v : depth) v *= scale;  // metric scale, float32 (spec §8)
  const std::vector<float> golden_depth = io.to_f32("full/depth");
  const testing::CompareResult d = testing::compare(depth, View(golden_depth).first(plane));
  EXPECT_TRUE(d.ok()) << d.describe("full/depth frame 0");
  const std::vector<float> golden_conf = io.to_f32("full/depth_conf");
  const testing::CompareResult c = testing::compare(reference::expp1(View(pre.data).subspan(plane, plane)),
                                                    View(golden_conf).first(plane));
  EXPECT_TRUE(c.ok()) << c.describe("full/depth_conf frame 0");
  std::printf("[reference] full/depth frame 0 max rel err %.3g, depth_conf %.3g\n", d.max_rel_err, c.max_rel_err);
}

TEST(ReferenceDptGolden, PointHeadPreactivationAndConfidence) {
  const FeatureMap pre = run_head("point_head", 4, false);
  expect_golden(pre.data, "point_head/preactivation");
  const size_t plane = 56 * 70;
  const std::vector<float> golden_conf = testing::golden_file("tiny_io.safetensors").to_f32("full/world_points_conf");
  const testing::CompareResult c = testing::compare(reference::expp1(View(pre.data).subspan(3 * plane, plane)),
                                                    View(golden_conf).first(plane));
  EXPECT_TRUE(c.ok()) << c.describe("full/world_points_conf frame 0");
}

}  // namespace
}  // namespace longstream
