// RoPE tables and token positions.
#include <gtest/gtest.h>

#include <cmath>

#include "engine/tables/rope_tables.hpp"
#include "tests/host/reference_golden.hpp"

namespace longstream {
namespace {

TEST(TablesRope, PositionsMatchGoldenTrace) {
  const auto& io = testing::golden_file("tiny_io.safetensors");
  const std::vector<float> golden = io.to_f32("trace/aggregator_rope_pos");  // I32 [26, 2]
  const std::vector<int32_t> pos = tables::rope_positions(4, 5, 6);
  ASSERT_EQ(pos.size(), golden.size());
  for (size_t i = 0; i < pos.size(); ++i) EXPECT_EQ(float(pos[i]), golden[i]) << "entry " << i;
}

TEST(TablesRope, PositionLayout) {
  const std::vector<int32_t> pos = tables::rope_positions(2, 3, 6);
  ASSERT_EQ(pos.size(), (6 + 6) * 2u);
  for (size_t t = 0; t < 6; ++t) EXPECT_EQ(pos[2 * t] | pos[2 * t + 1], 0);
  EXPECT_EQ(pos[2 * 6], 1);      // patch (0,0) -> (1,1)
  EXPECT_EQ(pos[2 * 6 + 1], 1);
  EXPECT_EQ(pos[2 * 11], 2);     // patch (1,2) -> (2,3)
  EXPECT_EQ(pos[2 * 11 + 1], 3);
}

TEST(TablesRope, TablesFollowTheFloat32Recipe) {
  const tables::RopeTables t = tables::rope_tables(37, 64, 100.0f);
  ASSERT_EQ(t.positions, 38u);
  ASSERT_EQ(t.frequencies, 16u);
  EXPECT_EQ(t.inv_freq[0], 1.0f);
  for (size_t k = 0; k < 16; ++k) {
    // θ_k = 100^(−k/16), rounded through float32 power and reciprocal.
    EXPECT_NEAR(t.inv_freq[k], std::pow(100.0, -double(k) / 16.0), 2e-7 * t.inv_freq[k]);
    EXPECT_EQ(t.cos[k], 1.0f);  // p = 0
    EXPECT_EQ(t.sin[k], 0.0f);
  }
  // Row p, column k: cos/sin of the float32 product p·θ_k.
  const size_t p = 29, k = 5;
  const float angle = float(p) * t.inv_freq[k];
  EXPECT_EQ(t.cos[p * 16 + k], float(std::cos(double(angle))));
  EXPECT_EQ(t.sin[p * 16 + k], float(std::sin(double(angle))));
  // The tiny case: head_dim 16 -> 4 frequencies 1, 100^-1/4, 0.1, 100^-3/4.
  const tables::RopeTables tiny = tables::rope_tables(5, 16, 100.0f);
  EXPECT_EQ(tiny.inv_freq[2], 0.1f);
}

TEST(TablesRope, MatchesReferenceRotation) {
  // Rotating with the float32 tables agrees with the reference rope2d.
  const size_t d = 64, heads = 2;
  const tables::RopeTables t = tables::rope_tables(12, d, 100.0f);
  const std::vector<int32_t> pos = tables::rope_positions(3, 4, 2);
  const size_t tokens = pos.size() / 2;
  std::vector<int32_t> py, px;
  for (size_t i = 0; i < tokens; ++i) {
    py.push_back(pos[2 * i]);
    px.push_back(pos[2 * i + 1]);
  }
  std::vector<float> x(tokens * heads * d);
  for (size_t i = 0; i < x.size(); ++i) x[i] = float(std::sin(0.37 * double(i)));
  const std::vector<float> ref = reference::rope2d(x, tokens, heads, d, py, px, 100.0f);
  const size_t half = d / 2, pairs = half / 2;
  for (size_t tk = 0; tk < tokens; ++tk)
    for (size_t h = 0; h < heads; ++h)
      for (size_t part = 0; part < 2; ++part) {
        const int32_t p = part == 0 ? py[tk] : px[tk];
        const float* u = &x[(tk * heads + h) * d + part * half];
        const float* r = &ref[(tk * heads + h) * d + part * half];
        for (size_t k = 0; k < pairs; ++k) {
          const float c = t.cos[size_t(p) * pairs + k], s = t.sin[size_t(p) * pairs + k];
          EXPECT_NEAR(u[k] * c - u[k + pairs] * s, r[k], 3e-7);
          EXPECT_NEAR(u[k + pairs] * c + u[k] * s, r[k + pairs], 3e-7);
        }
      }
}

TEST(TablesRope, RejectsBadHeadDim) {
  EXPECT_THROW(tables::rope_tables(4, 18, 100.0f), std::invalid_argument);
}

}  // namespace
}  // namespace longstream
