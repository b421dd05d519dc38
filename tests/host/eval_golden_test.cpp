// The official evaluation references in tiny_io.safetensors (eval/, README section 6),
// recomputed in float64: to 1e-12 relative (README section 10, last sentence).
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "engine/eval/point_cloud_metrics.hpp"
#include "engine/eval/trajectory_metrics.hpp"
#include "engine/pose/camera.hpp"
#include "tests/support/compare.hpp"
#include "tests/support/golden.hpp"

namespace {

using namespace longstream::eval;
using longstream::testing::golden_file;
constexpr double kTol = 1e-12;

std::vector<Vec3d> centers(const std::string& name) {
  const auto v = golden_file("tiny_io.safetensors").to_f64(name);
  std::vector<Vec3d> out(v.size() / 3);
  for (size_t i = 0; i < out.size(); ++i) out[i] = {v[3 * i], v[3 * i + 1], v[3 * i + 2]};
  return out;
}

double scalar(const std::string& name) { return golden_file("tiny_io.safetensors").to_f64(name).at(0); }

void expect_rel(double actual, double ref, const std::string& label) {
  EXPECT_LE(std::fabs(actual - ref), kTol * std::fabs(ref)) << label << ": " << actual << " vs " << ref;
}

// The stored camera centres are -R^T t of the float32 extrinsics, in float64.
TEST(EvalGolden, CameraCentersFromExtrinsics) {
  const auto& io = golden_file("tiny_io.safetensors");
  for (auto [extr_name, center_name] : {std::pair{"stream_causal/extrinsics_w2c", "eval/pred_camera_centers"},
                                        std::pair{"eval/gt_extrinsics_w2c", "eval/gt_camera_centers"}}) {
    const auto e = io.to_f32(extr_name);
    const auto ref = io.to_f64(center_name);
    std::vector<double> got;
    for (size_t i = 0; i < e.size() / 12; ++i) {
      const auto c = longstream::pose::camera_center(longstream::pose::CameraW2C::from_3x4(&e[12 * i]));
      got.insert(got.end(), c.begin(), c.end());
    }
    auto cmp = longstream::testing::compare(std::span<const double>(got), std::span<const double>(ref), kTol, kTol);
    EXPECT_TRUE(cmp.ok()) << cmp.describe(center_name);
  }
}

class AteGolden : public ::testing::TestWithParam<bool> {};

TEST_P(AteGolden, MatchesOfficialAteRmse) {
  const bool with_scale = GetParam();
  const std::string p = with_scale ? "eval/ate_sim3/" : "eval/ate_se3/";
  const auto pred = centers("eval/pred_camera_centers");
  const auto gt = centers("eval/gt_camera_centers");
  const AteResult r = absolute_trajectory_error(pred, gt, with_scale);
  expect_rel(r.error.rmse, scalar(p + "ate_rmse"), p + "ate_rmse");
  expect_rel(r.error.mean, scalar(p + "ate_mean"), p + "ate_mean");
  expect_rel(r.error.median, scalar(p + "ate_median"), p + "ate_median");
  expect_rel(r.alignment.scale, scalar(p + "sim3_scale"), p + "sim3_scale");
  EXPECT_EQ(r.error.count, pred.size());
  const auto& io = golden_file("tiny_io.safetensors");
  const auto R = io.to_f64(p + "sim3_rotation");
  const auto t = io.to_f64(p + "sim3_translation");
  auto cr = longstream::testing::compare(std::span<const double>(r.alignment.R.data(), 9),
                                         std::span<const double>(R), kTol, kTol);
  EXPECT_TRUE(cr.ok()) << cr.describe(p + "sim3_rotation");
  auto ct = longstream::testing::compare(std::span<const double>(r.alignment.t.data(), 3),
                                         std::span<const double>(t), kTol, kTol);
  EXPECT_TRUE(ct.ok()) << ct.describe(p + "sim3_translation");
  // The figure quoted in the README.
  if (with_scale) {
    EXPECT_NEAR(r.error.rmse, 0.44404269871997926, 1e-12);
  }
}

INSTANTIATE_TEST_SUITE_P(Scale, AteGolden, ::testing::Values(true, false),
                         [](const auto& info) { return info.param ? std::string("Sim3") : std::string("SE3"); });

class ChamferGolden : public ::testing::TestWithParam<bool> {};

TEST_P(ChamferGolden, MatchesOfficialChamferAndF1) {
  const bool voxel = GetParam();
  const std::string p = voxel ? "eval/chamfer_voxel0.2/" : "eval/chamfer/";
  const auto& io = golden_file("tiny_io.safetensors");
  const auto pred = to_points3d(io.to_f32("eval/points_pred"));
  const auto gt = to_points3d(io.to_f32("eval/points_gt"));
  PointCloudOptions opt;
  opt.threshold = 0.25;
  if (voxel) opt.voxel_size = 0.2;
  const auto m = chamfer_and_f1(pred, gt, opt);
  ASSERT_TRUE(m.has_value());
  expect_rel(m->cd, scalar(p + "cd"), p + "cd");
  expect_rel(m->acc, scalar(p + "acc"), p + "acc");
  expect_rel(m->comp, scalar(p + "comp"), p + "comp");
  expect_rel(m->f1, scalar(p + "f1"), p + "f1");
  EXPECT_EQ(double(m->num_pred), scalar(p + "num_pred_points"));
  EXPECT_EQ(double(m->num_gt), scalar(p + "num_gt_points"));
}

INSTANTIATE_TEST_SUITE_P(Voxel, ChamferGolden, ::testing::Values(false, true),
                         [](const auto& info) { return info.param ? std::string("Voxel02") : std::string("Plain"); });

}  // namespace
