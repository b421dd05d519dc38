// UV positional embedding of the DPT heads against the golden trace.
#include <gtest/gtest.h>

#include <cmath>

#include "engine/tables/uv_pos_embed.hpp"
#include "tests/host/reference_golden.hpp"

namespace longstream {
namespace {

using testing::tiny_trace;

TEST(TablesUvPosEmbed, LinspaceIsTorchFloat32) {
  EXPECT_EQ(tables::linspace_f32(-1.0, 1.0, 5), (std::vector<float>{-1.0f, -0.5f, 0.0f, 0.5f, 1.0f}));
  EXPECT_EQ(tables::linspace_f32(0.25, 0.75, 1), std::vector<float>{0.25f});
  EXPECT_TRUE(tables::linspace_f32(0.0, 1.0, 0).empty());
  // Odd length: the centre is end − (N−1−i)·step in float32, not an exact 0.
  const double a = 0.8 * 36.0 / 37.0;
  const std::vector<float> g = tables::linspace_f32(-a, a, 37);
  const float step = (float(a) - float(-a)) / 36.0f;
  EXPECT_EQ(g[18], float(a) - step * 18.0f);
  EXPECT_EQ(g[17], float(-a) + step * 17.0f);
  EXPECT_EQ(g[36], float(a));
}

TEST(TablesUvPosEmbed, LayoutAndRange) {
  const size_t c = 16, rows = 3, cols = 4;
  const std::vector<float> pe = tables::uv_pos_embed(c, rows, cols, 70.0 / 56.0);
  ASSERT_EQ(pe.size(), c * rows * cols);
  // k = 0 has ω = 1: sin(u)/cos(u) on the first channel of each block.
  const double diag = std::sqrt((70.0 / 56.0) * (70.0 / 56.0) + 1.0);
  const float u0 = float(-(70.0 / 56.0) / diag * 3.0 / 4.0);
  const float v2 = float(1.0 / diag * 2.0 / 3.0);
  const size_t plane = rows * cols, q = c / 4;
  EXPECT_EQ(pe[0 * q * plane + 0], float(std::sin(double(u0))));
  EXPECT_EQ(pe[1 * q * plane + 0], float(std::cos(double(u0))));
  EXPECT_EQ(pe[2 * q * plane + 2 * cols + 1], float(std::sin(double(v2))));
  EXPECT_EQ(pe[3 * q * plane + 2 * cols + 1], float(std::cos(double(v2))));
  for (float value : pe) EXPECT_LE(std::fabs(value), 1.0f);
  const std::vector<float> scaled = tables::uv_pos_embed_scaled(c, rows, cols, 70.0 / 56.0);
  for (size_t i = 0; i < pe.size(); ++i) EXPECT_EQ(scaled[i], pe[i] * 0.1f);
}

TEST(TablesUvPosEmbed, MatchesDepthHeadProjectionTrace) {
  // resize{i}_in = project{i}_out + 0.1·PE(oc_i; 4, 5) in the golden run.
  const size_t channels[4] = {16, 32, 64, 64};
  for (size_t i = 0; i < 4; ++i) {
    const std::vector<float> in = tiny_trace("depth_head/resize" + std::to_string(i) + "_in");
    const std::vector<float> proj = tiny_trace("depth_head/project" + std::to_string(i) + "_out");
    const std::vector<float> pe = tables::uv_pos_embed_scaled(channels[i], 4, 5, 70.0 / 56.0);
    ASSERT_EQ(pe.size(), in.size());
    double worst = 0;
    for (size_t j = 0; j < pe.size(); ++j) {
      const double diff = double(in[j]) - double(proj[j]);
      // Both traces are float32 roundings: allow their half-ulps plus the PE rounding.
      const double bound = 1.2e-7 * std::max(std::fabs(in[j]), std::fabs(proj[j])) + 1e-8;
      EXPECT_NEAR(diff, pe[j], bound) << "projection " << i << " element " << j;
      worst = std::max(worst, std::fabs(diff - pe[j]));
    }
    std::printf("[uv_pe] projection %zu: max |(in - proj) - 0.1 PE| = %.3g\n", i, worst);
  }
}

TEST(TablesUvPosEmbed, RejectsBadArguments) {
  EXPECT_THROW(tables::uv_pos_embed(18, 4, 5, 1.25), std::invalid_argument);
  EXPECT_THROW(tables::uv_pos_embed(16, 0, 5, 1.25), std::invalid_argument);
  EXPECT_THROW(tables::uv_pos_embed(16, 4, 5, 0.0), std::invalid_argument);
}

}  // namespace
}  // namespace longstream
