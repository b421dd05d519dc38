// Absolute poses, extrinsics and intrinsics recomputed from each procedure's stored
// rel_pose_enc and the global keyframe_indices, against the golden references
// (../shared/golden/README.md section 5; tolerance of section 10).
#include <gtest/gtest.h>

#include <vector>

#include "engine/pose/camera.hpp"
#include "engine/pose/keyframe_schedule.hpp"
#include "engine/pose/pose_chain.hpp"
#include "tests/support/compare.hpp"
#include "tests/support/golden.hpp"
#include "tests/support/param_names.hpp"

namespace {

using namespace longstream::pose;
using longstream::testing::golden_file;
using longstream::testing::kGoldenTol;

class PoseGolden : public ::testing::TestWithParam<const char*> {};

TEST_P(PoseGolden, ComposedPosesMatchReference) {
  const auto& io = golden_file("tiny_io.safetensors");
  const std::string prefix = std::string(GetParam()) + "/";
  const auto rel = io.to_f32(prefix + "rel_pose_enc");
  const auto kf = io.to_f64("keyframe_indices");
  const auto& shape = io.tensor("images").shape;
  const int H = int(shape[2]), W = int(shape[3]);
  const size_t S = kf.size();
  ASSERT_EQ(rel.size(), S * 9);

  std::vector<PoseEncoding> rel_enc(S);
  std::vector<int64_t> refs(S);
  for (size_t s = 0; s < S; ++s) {
    for (int k = 0; k < 9; ++k) rel_enc[s][k] = rel[9 * s + k];
    refs[s] = int64_t(kf[s]);
  }
  const auto abs = compose_absolute(rel_enc, refs);

  std::vector<float> abs_flat, extr_flat, intr_flat;
  for (const auto& a : abs) {
    abs_flat.insert(abs_flat.end(), a.begin(), a.end());
    const auto e = extrinsics_from_encoding(a).as_3x4();
    extr_flat.insert(extr_flat.end(), e.begin(), e.end());
    const auto k = intrinsics_from_encoding(a, H, W).as_3x3();
    intr_flat.insert(intr_flat.end(), k.begin(), k.end());
  }
  const auto ref_abs = io.to_f32(prefix + "abs_pose_enc");
  const auto ref_extr = io.to_f32(prefix + "extrinsics_w2c");
  const auto ref_intr = io.to_f32(prefix + "intrinsics");
  EXPECT_TENSOR_NEAR(std::span<const float>(abs_flat), std::span<const float>(ref_abs), kGoldenTol,
                     kGoldenTol, prefix + "abs_pose_enc");
  EXPECT_TENSOR_NEAR(std::span<const float>(extr_flat), std::span<const float>(ref_extr), kGoldenTol,
                     kGoldenTol, prefix + "extrinsics_w2c");
  EXPECT_TENSOR_NEAR(std::span<const float>(intr_flat), std::span<const float>(ref_intr), kGoldenTol,
                     kGoldenTol, prefix + "intrinsics");

  // The incremental chain gives the same encodings as the whole-sequence call.
  PoseChain chain;
  for (size_t s = 0; s < S; ++s) EXPECT_EQ(chain.add(rel_enc[s], refs[s]), abs[s]);
}

INSTANTIATE_TEST_SUITE_P(Procedures, PoseGolden,
                         ::testing::Values("full", "batch_refresh", "stream_causal", "stream_window"),
                         longstream::testing::StringParamName());

TEST(PoseGolden, KeyframeScheduleMatchesGoldenTensors) {
  const auto& io = golden_file("tiny_io.safetensors");
  const auto flags = io.to_f64("is_keyframe");
  const auto kf = io.to_f64("keyframe_indices");
  KeyframeSchedule schedule(4);  // the tiny case's stride (README section 4)
  const auto f = schedule.keyframe_flags(int64_t(flags.size()));
  const auto r = schedule.references(int64_t(kf.size()));
  for (size_t s = 0; s < flags.size(); ++s) {
    EXPECT_EQ(f[s], int32_t(flags[s])) << "frame " << s;
    EXPECT_EQ(r[s], int64_t(kf[s])) << "frame " << s;
  }
}

TEST(PoseGolden, Frame0KeepsItsPredictedPose) {
  const auto& io = golden_file("tiny_io.safetensors");
  const auto rel = io.to_f32("stream_causal/rel_pose_enc");
  PoseEncoding r0;
  for (int k = 0; k < 9; ++k) r0[k] = rel[k];
  PoseChain chain;
  const auto a0 = chain.add(r0, 0);
  for (int k = 0; k < 3; ++k) EXPECT_EQ(a0[k], r0[k]);
  EXPECT_EQ(a0[7], r0[7]);
  EXPECT_EQ(a0[8], r0[8]);
  // Not the identity: the stored prediction has a non-zero translation.
  EXPECT_GT(std::abs(r0[0]) + std::abs(r0[1]) + std::abs(r0[2]), 1e-3f);
}

}  // namespace
