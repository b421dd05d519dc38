// DINOv2 positional-table resize against the golden table and the float64 formula.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "engine/tables/pos_embed_resize.hpp"
#include "tests/host/reference_golden.hpp"
#include "tests/support/compare.hpp"

namespace longstream {
namespace {

using testing::tiny_trace;
using testing::tiny_weight;

// Spec §3.3 in float64 (independent of the float32 emulation).
std::vector<double> resize_axis_f64(const std::vector<double>& line, size_t out) {
  const size_t in = line.size();
  const double sigma = double(in) / double(out);
  const double support = sigma >= 1 ? 2 * sigma : 2;
  const double phi = std::max(sigma, 1.0);
  auto keys = [](double x) {
    x = std::fabs(x);
    if (x < 1) return (1.5 * x - 2.5) * x * x + 1;
    if (x < 2) return -0.5 * (((x - 5) * x + 8) * x - 4);
    return 0.0;
  };
  std::vector<double> result(out);
  for (size_t i = 0; i < out; ++i) {
    const double c = sigma * (double(i) + 0.5);
    const auto j0 = size_t(std::max(0.0, std::trunc(c - support + 0.5)));
    const auto j1 = size_t(std::min(double(in), std::trunc(c + support + 0.5)));
    double total = 0, acc = 0;
    for (size_t j = j0; j < j1; ++j) total += keys((double(j) - c + 0.5) / phi);
    for (size_t j = j0; j < j1; ++j) acc += keys((double(j) - c + 0.5) / phi) / total * line[j];
    result[i] = acc;
  }
  return result;
}

std::vector<double> resize_grid_f64(const std::vector<float>& grid, size_t g, size_t ch,
                                    size_t rows, size_t cols) {
  std::vector<double> tmp(g * cols * ch), out(rows * cols * ch);
  for (size_t r = 0; r < g; ++r)
    for (size_t k = 0; k < ch; ++k) {
      std::vector<double> line(g);
      for (size_t c = 0; c < g; ++c) line[c] = grid[(r * g + c) * ch + k];
      const auto res = resize_axis_f64(line, cols);
      for (size_t c = 0; c < cols; ++c) tmp[(r * cols + c) * ch + k] = res[c];
    }
  for (size_t c = 0; c < cols; ++c)
    for (size_t k = 0; k < ch; ++k) {
      std::vector<double> line(g);
      for (size_t r = 0; r < g; ++r) line[r] = tmp[(r * cols + c) * ch + k];
      const auto res = resize_axis_f64(line, rows);
      for (size_t r = 0; r < rows; ++r) out[(r * cols + c) * ch + k] = res[r];
    }
  return out;
}

TEST(TablesPosEmbed, MatchesGoldenTinyTable) {
  const std::vector<float> pos = tiny_weight("aggregator.patch_embed.pos_embed");
  const std::vector<float> golden = tiny_trace("vit_pos_embed_interpolated");
  const std::vector<float> table = tables::interpolate_pos_embed(pos, 37, 64, 4, 5);
  ASSERT_EQ(table.size(), golden.size());
  size_t exact = 0;
  double max_err = 0;
  for (size_t i = 0; i < table.size(); ++i) {
    exact += table[i] == golden[i];
    max_err = std::max(max_err, double(std::fabs(table[i] - golden[i])));
  }
  for (size_t i = 0; i < 64; ++i) EXPECT_EQ(table[i], golden[i]) << "cls row, channel " << i;
  // Achieved: 1140 of 1344 values bit-identical; the rest differ by a few float32 ulps
  // (max 1.12e-8 absolute, at |values| ~0.3), see the header.
  EXPECT_GE(exact, 1140u);
  EXPECT_LE(max_err, 1.2e-8);
  EXPECT_TENSOR_NEAR(std::span<const float>(table), std::span<const float>(golden), 1e-7, 0.0,
                     "vit_pos_embed_interpolated");
  std::printf("[pos_embed] %zu/%zu bit-exact, max abs err %.3g\n", exact, table.size(), max_err);
}

TEST(TablesPosEmbed, FollowsTheFloat64FormulaForKittiAndTallGrids) {
  const std::vector<float> pos = tiny_weight("aggregator.patch_embed.pos_embed");
  const std::vector<float> grid(pos.begin() + 64, pos.end());
  for (auto [rows, cols] : {std::pair<size_t, size_t>{11, 37}, {28, 37}, {4, 5}, {40, 45}}) {
    const std::vector<float> table = tables::resize_grid_bicubic_aa(grid, 37, 37, 64, rows, cols);
    const std::vector<double> ref = resize_grid_f64(grid, 37, 64, rows, cols);
    const std::vector<double> got(table.begin(), table.end());
    // float32 σ = 37/m and centres σ(i + 0.5) shift the samples by up to ~1e-6 pixel in
    // PyTorch's float32 kernel (measured: ≤ 3.5e-6 of max|ref| up to 40×45).
    EXPECT_TENSOR_NEAR(std::span<const double>(got), std::span<const double>(ref), 1e-5, 0.0,
                       "resize " + std::to_string(rows) + "x" + std::to_string(cols));
  }
}

TEST(TablesPosEmbed, IdentityAlongAn37Axis) {
  const tables::ResampleAxis axis = tables::antialiased_bicubic_axis(37, 37);
  for (size_t i = 0; i < 37; ++i) {
    for (size_t j = 0; j < axis.count[i]; ++j) {
      const float expected = axis.first[i] + j == i ? 1.0f : 0.0f;
      EXPECT_EQ(std::fabs(axis.weights[i * axis.max_taps + j]), expected) << i << "," << j;
    }
  }
  // 518-wide input: the 37 columns pass through unchanged, only rows are resampled.
  const std::vector<float> pos = tiny_weight("aggregator.patch_embed.pos_embed");
  const std::vector<float> grid(pos.begin() + 64, pos.end());
  const std::vector<float> cols_only = tables::resize_grid_bicubic_aa(grid, 37, 37, 64, 37, 37);
  EXPECT_EQ(cols_only, grid);
}

TEST(TablesPosEmbed, Exact518SquareReturnsTheTable) {
  const std::vector<float> pos = tiny_weight("aggregator.patch_embed.pos_embed");
  EXPECT_EQ(tables::interpolate_pos_embed(pos, 37, 64, 37, 37), pos);
}

TEST(TablesPosEmbed, WeightsArePartitionsOfUnity) {
  for (size_t out : {1, 4, 11, 28, 37, 50}) {
    const tables::ResampleAxis axis = tables::antialiased_bicubic_axis(37, out);
    for (size_t i = 0; i < out; ++i) {
      double sum = 0;
      for (size_t j = 0; j < axis.count[i]; ++j) sum += axis.weights[i * axis.max_taps + j];
      EXPECT_NEAR(sum, 1.0, 1e-6) << "37->" << out << " output " << i;
      EXPECT_LE(axis.first[i] + axis.count[i], 37u);
    }
  }
}

TEST(TablesPosEmbed, RejectsWrongSizes) {
  const std::vector<float> too_small(10, 0.0f);
  EXPECT_THROW(tables::interpolate_pos_embed(too_small, 37, 64, 4, 5), std::invalid_argument);
  const std::vector<float> pos((1 + 37 * 37) * 2, 0.0f);
  EXPECT_THROW(tables::interpolate_pos_embed(pos, 37, 2, 0, 5), std::invalid_argument);
  EXPECT_THROW(tables::antialiased_bicubic_axis(0, 3), std::invalid_argument);
}

}  // namespace
}  // namespace longstream
