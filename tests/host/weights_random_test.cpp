// Random weights: deterministic per (seed, name), independent of call order and
// threads, with the per-kind scales of the golden weights (README section 3).
#include <gtest/gtest.h>

#include <cmath>

#include "engine/weights/random_weights.hpp"
#include "tests/support/golden.hpp"

namespace longstream::weights {
namespace {

struct Stats {
  double mean = 0, std = 0, min = 1e30, max = -1e30;
};

Stats stats(const std::vector<float>& v) {
  Stats s;
  for (float x : v) {
    s.mean += x;
    s.min = std::min<double>(s.min, x);
    s.max = std::max<double>(s.max, x);
  }
  s.mean /= v.size();
  for (float x : v) s.std += (x - s.mean) * (x - s.mean);
  s.std = std::sqrt(s.std / v.size());
  return s;
}

TEST(WeightsRandom, DeterministicAndOrderIndependent) {
  const ModelConfig tiny = config_from_weights(longstream::testing::golden_file("tiny_weights.safetensors"));
  RandomWeights a(tiny), b(tiny), c(tiny, 7);
  const std::string name = "longstream.aggregator.global_blocks.3.mlp.fc1.weight";
  const auto first = a.generate(name);
  b.generate("longstream.scale_token");  // other calls in between change nothing
  EXPECT_EQ(b.generate(name), first);
  EXPECT_NE(c.generate(name), first);
  EXPECT_NE(a.generate("longstream.aggregator.global_blocks.4.mlp.fc1.weight"), first);
  std::vector<float> wrong(3);
  EXPECT_THROW(a.fill(a.spec(name), wrong), std::invalid_argument);
  EXPECT_THROW(a.spec("longstream.nope"), std::out_of_range);
}

TEST(WeightsRandom, ScalesFollowTheParameterKind) {
  RandomWeights r(ModelConfig::released());
  // Large tensor (filled by several threads): N(0, 1/fan_in) with fan_in 1024.
  const auto fc1 = stats(r.generate("longstream.aggregator.frame_blocks.0.mlp.fc1.weight"));
  EXPECT_NEAR(fc1.mean, 0, 1e-3);
  EXPECT_NEAR(fc1.std, 1 / 32.0, 1e-3);
  const auto conv = stats(r.generate("longstream.point_head.scratch.layer4_rn.weight"));  // in 1024*3*3
  EXPECT_NEAR(conv.std, 1 / std::sqrt(9216.0), 5e-4);
  const auto convt = stats(r.generate("longstream.point_head.resize_layers.0.weight"));  // 1/in_ch = 1/256
  EXPECT_NEAR(convt.std, 1 / 16.0, 2e-3);
  const auto ln = stats(r.generate("longstream.aggregator.patch_embed.norm.weight"));
  EXPECT_NEAR(ln.mean, 1, 0.02);
  EXPECT_NEAR(ln.std, 0.1, 0.02);
  const auto gamma = stats(r.generate("longstream.rel_pose_head.trunk.1.ls1.gamma"));
  EXPECT_GE(gamma.min, 0.2);
  EXPECT_LT(gamma.max, 0.5);
  EXPECT_NEAR(gamma.mean, 0.35, 0.01);
  const auto bias = stats(r.generate("longstream.aggregator.frame_blocks.0.mlp.fc1.bias"));
  EXPECT_NEAR(bias.std, 0.02, 0.003);
  const auto pos = stats(r.generate("longstream.aggregator.patch_embed.pos_embed"));
  EXPECT_NEAR(pos.std, 0.5, 0.01);
  // Pose output conditioning: qw and fov biases shifted, fov rows damped.
  const auto b = r.generate("longstream.rel_pose_head.pose_branch.fc2.bias");
  EXPECT_GT(b[6], 0.35);
  EXPECT_GT(b[7], 0.1);
  EXPECT_GT(b[8], 0.1);
  const auto w = r.generate("longstream.rel_pose_head.pose_branch.fc2.weight");
  std::vector<float> row0(w.begin(), w.begin() + 1024), row8(w.begin() + 8 * 1024, w.end());
  EXPECT_NEAR(stats(row0).std, 0.5 / 32, 3e-3);
  EXPECT_NEAR(stats(row8).std, 0.15 / 32, 1e-3);
}

}  // namespace
}  // namespace longstream::weights
