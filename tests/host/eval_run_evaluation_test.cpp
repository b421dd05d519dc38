// The evaluation of run folders (engine/eval/run_evaluation.*) on hand-made folders with
// known answers: trajectories related by a known similarity, clouds a known distance
// apart, the cloud and trajectory file readers, and the two key sets of to_json.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <string>
#include <vector>

#include "engine/eval/point_cloud_file.hpp"
#include "engine/eval/run_evaluation.hpp"
#include "tests/support/golden.hpp"

namespace {

namespace fs = std::filesystem;
using namespace longstream::eval;

// Rotation by `a` radians about z, row-major (so that rotations compose by adding angles).
Mat3d rotation_z(double a) {
  const double c = std::cos(a), s = std::sin(a);
  return {c, -s, 0, s, c, 0, 0, 0, 1};
}

// A run folder whose 5 predicted cameras (abs_pose.txt, w2c) turn about z along a curve,
// and a KITTI GT (c2w) of the first 4 of them mapped by gt = 2 Rz(0.5) p + (1, -2, 3).
struct TrajectoryCase {
  std::string run_dir, gt_path;
  Similarity truth{2.0, rotation_z(0.5), {1, -2, 3}};
};

TrajectoryCase write_trajectory_case(const std::string& label) {
  TrajectoryCase t;
  const std::string dir = longstream::testing::temp_dir(label);
  t.run_dir = dir + "/run";
  t.gt_path = dir + "/gt_kitti.txt";
  fs::create_directories(t.run_dir + "/poses");
  std::ofstream pred(run_pose_file(t.run_dir)), gt(t.gt_path);
  pred << std::setprecision(17) << "# w2c\n";
  gt << std::setprecision(17);
  for (int i = 0; i < 5; ++i) {
    const Vec3d centre{0.3 * i, 0.1 * i * i, 1.0 - 0.2 * i};
    const Mat3d w2c = rotation_z(-0.2 * i);
    const Vec3d w2c_t = Similarity{-1.0, w2c, {0, 0, 0}}.apply(centre);  // -R c
    pred << i;
    for (double v : w2c) pred << ' ' << v;
    for (double v : w2c_t) pred << ' ' << v;
    pred << '\n';
    if (i == 4) continue;  // a predicted frame without ground truth
    const Mat3d gt_rot = rotation_z(0.5 + 0.2 * i);
    const Vec3d gt_centre = t.truth.apply(centre);
    for (int r = 0; r < 3; ++r)
      gt << gt_rot[3 * r] << ' ' << gt_rot[3 * r + 1] << ' ' << gt_rot[3 * r + 2] << ' ' << gt_centre[r]
         << (r < 2 ? ' ' : '\n');
  }
  return t;
}

TEST(RunEvaluation, TrajectoryRecoversAKnownSimilarity) {
  const TrajectoryCase t = write_trajectory_case("run_eval_traj");
  ASSERT_EQ(detect_trajectory_format(t.gt_path), TrajectoryFormat::Kitti);
  const PoseEvaluation p = evaluate_run_trajectory(t.run_dir, t.gt_path, TrajectoryFormat::Kitti, true);
  EXPECT_EQ(p.num_predicted, 5u);
  EXPECT_EQ(p.pred_centres.size(), 4u);
  EXPECT_EQ(p.ate.error.count, 4u);
  EXPECT_LT(p.ate.error.rmse, 1e-12);
  EXPECT_NEAR(p.ate.alignment.scale, 2.0, 1e-12);
  for (int k = 0; k < 9; ++k) EXPECT_NEAR(p.ate.alignment.R[size_t(k)], t.truth.R[size_t(k)], 1e-12) << k;
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(p.ate.alignment.t[size_t(k)], t.truth.t[size_t(k)], 1e-12) << k;
  const auto aligned = p.aligned_prediction();
  for (size_t i = 0; i < aligned.size(); ++i)
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(aligned[i][size_t(k)], p.gt_centres[i][size_t(k)], 1e-12);
  // The same motion, so no relative error either.
  ASSERT_TRUE(p.rpe);
  EXPECT_EQ(p.rpe->translation.count, 3u);
  EXPECT_LT(p.rpe->translation.rmse, 1e-12);
  EXPECT_LT(p.rpe->rotation_deg.rmse, 1e-6);

  // Without scale the GT is twice as large as the best rigid fit can reach.
  const PoseEvaluation se3 = evaluate_run_trajectory(t.run_dir, t.gt_path, TrajectoryFormat::Kitti, false);
  EXPECT_EQ(se3.ate.alignment.scale, 1.0);
  EXPECT_FALSE(se3.ate.align_scale);
  EXPECT_GT(se3.ate.error.rmse, 0.1);
}

TEST(RunEvaluation, TrajectoryErrorsNameTheProblem) {
  const TrajectoryCase t = write_trajectory_case("run_eval_traj_bad");
  try {
    evaluate_run_trajectory(t.run_dir + "/nowhere", t.gt_path, TrajectoryFormat::Kitti, true);
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("abs_pose.txt"), std::string::npos) << e.what();
  }
  const std::string two = fs::path(t.gt_path).parent_path() / "two.txt";
  std::ofstream(two) << "1 0 0 0 0 1 0 0 0 0 1 0\n1 0 0 1 0 1 0 0 0 0 1 0\n";
  try {
    evaluate_run_trajectory(t.run_dir, two, TrajectoryFormat::Kitti, true);
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("only 2 predicted frames (of 5)"), std::string::npos) << e.what();
  }
}

TEST(RunEvaluation, DetectsTrajectoryFormatFromTheFirstDataLine) {
  const std::string dir = longstream::testing::temp_dir("run_eval_detect");
  std::ofstream(dir + "/tum.txt") << "# t tx ty tz qx qy qz qw\n\n0.5 1 2 3 0 0 0 1\n";
  std::ofstream(dir + "/w2c.txt") << "0 1 0 0 0 1 0 0 0 1 0 0 0\n";
  std::ofstream(dir + "/five.txt") << "  # header\n1 2 3 4 5\n";
  std::ofstream(dir + "/empty.txt") << "# nothing\n\n";
  EXPECT_EQ(detect_trajectory_format(dir + "/tum.txt"), TrajectoryFormat::Tum);
  EXPECT_EQ(detect_trajectory_format(dir + "/w2c.txt"), TrajectoryFormat::W2C);
  try {
    detect_trajectory_format(dir + "/five.txt");
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("five.txt:2: cannot tell the trajectory format from 5 values"),
              std::string::npos) << e.what();
  }
  EXPECT_THROW(detect_trajectory_format(dir + "/empty.txt"), std::runtime_error);
  EXPECT_THROW(detect_trajectory_format(dir + "/missing.txt"), std::runtime_error);
}

// A little-endian .npy of float64 ('<f8') or float32 ('<f4') values.
void write_npy(const std::string& path, const std::string& shape, const std::vector<double>& values, bool f64) {
  std::string dict = "{'descr': '" + std::string(f64 ? "<f8" : "<f4") + "', 'fortran_order': False, 'shape': " +
                     shape + ", }";
  dict += std::string(63 - (10 + dict.size()) % 64, ' ') + "\n";
  std::ofstream out(path, std::ios::binary);
  out.write("\x93NUMPY\x01\x00", 8);
  out.put(char(dict.size() & 0xff)).put(char(dict.size() >> 8));
  out << dict;
  for (double v : values) {
    const float f = float(v);
    if (f64)
      out.write(reinterpret_cast<const char*>(&v), 8);
    else
      out.write(reinterpret_cast<const char*>(&f), 4);
  }
}

// A binary PLY of float32 x, y, z and uchar colours.
void write_xyz_rgb_ply(const std::string& path, const std::vector<float>& xyz) {
  std::ofstream out(path, std::ios::binary);
  out << "ply\nformat binary_little_endian 1.0\nelement vertex " << xyz.size() / 3
      << "\nproperty float x\nproperty float y\nproperty float z\nproperty uchar red\nproperty uchar green\n"
         "property uchar blue\nend_header\n";
  for (size_t i = 0; i < xyz.size(); i += 3) {
    out.write(reinterpret_cast<const char*>(&xyz[i]), 12);
    out.write("\x10\x20\x30", 3);
  }
}

TEST(RunEvaluation, ReadsPointCloudFiles) {
  const std::string dir = longstream::testing::temp_dir("run_eval_read_cloud");
  write_npy(dir + "/grid.npy", "(2, 2, 3)", {0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11}, true);
  write_npy(dir + "/square.npy", "(2, 2)", {0, 1, 2, 3}, true);
  write_xyz_rgb_ply(dir + "/c.ply", {0.5f, -1, 2, 3, 4, 5});
  std::ofstream(dir + "/c.txt") << "0 0 0\n";
  const auto grid = read_point_cloud(dir + "/grid.npy");
  ASSERT_EQ(grid.size(), 4u);
  EXPECT_EQ(grid[3], (Point3d{9, 10, 11}));
  EXPECT_EQ(read_point_cloud(dir + "/c.ply"), (std::vector<Point3d>{{0.5, -1, 2}, {3, 4, 5}}));
  for (const char* bad : {"square.npy", "c.txt", "missing.ply"})
    EXPECT_THROW(read_point_cloud(dir + "/" + bad), std::runtime_error) << bad;
}

TEST(RunEvaluation, CloudsAreAlignedAndMeasuredPerBranch) {
  const std::string run = longstream::testing::temp_dir("run_eval_clouds");
  fs::create_directories(run + "/points");
  // point_head: a unit square at z = 0.1 (float64 in the file, read as float32), the .npy
  // taking precedence over a .ply beside it; dpt_unproj: the same square 0.5 higher, as PLY.
  const std::vector<double> square = {0, 0, 0.1, 1, 0, 0.1, 0, 1, 0.1, 1, 1, 0.1};
  write_npy(run + "/points/point_head_full.npy", "(4, 3)", square, true);
  write_xyz_rgb_ply(run + "/points/point_head_full.ply", {9, 9, 9});
  std::vector<float> higher;
  for (size_t i = 0; i < square.size(); ++i) higher.push_back(float(square[i] + (i % 3 == 2 ? 0.5 : 0)));
  write_xyz_rgb_ply(run + "/points/dpt_unproj_full.ply", higher);
  // GT: the square mapped by x -> 2 x + (0, 0, 1), in float64.
  const Similarity alignment{2.0, {1, 0, 0, 0, 1, 0, 0, 0, 1}, {0, 0, 1}};
  std::vector<Point3d> gt;
  for (size_t i = 0; i < square.size(); i += 3)
    gt.push_back(alignment.apply({square[i], square[i + 1], square[i + 2]}));

  PointCloudOptions options;
  options.threshold = 0.5;
  const auto clouds = evaluate_run_clouds(run, gt, alignment, options);
  ASSERT_EQ(clouds.size(), 2u);
  EXPECT_EQ(clouds[0].branch, "point_head");
  EXPECT_EQ(clouds[1].branch, "dpt_unproj");
  // 0.1 read as float32, doubled: the only error left.
  const double f32_error = 2 * std::fabs(double(float(0.1)) - 0.1);
  const PointCloudMetrics& head = clouds[0].metrics;
  EXPECT_EQ(head.num_pred, 4u);
  EXPECT_EQ(head.num_gt, 4u);
  EXPECT_NEAR(head.acc, f32_error, 1e-15);
  EXPECT_NEAR(head.cd, 2 * f32_error, 1e-15);
  EXPECT_EQ(head.f1, 1.0);
  // 0.5 higher, doubled: 1 apart, beyond the threshold.
  const PointCloudMetrics& dpt = clouds[1].metrics;
  EXPECT_NEAR(dpt.acc, 1.0, 1e-6);
  EXPECT_NEAR(dpt.comp, 1.0, 1e-6);
  EXPECT_NEAR(dpt.cd, 2.0, 1e-6);
  EXPECT_EQ(dpt.precision, 0.0);
  EXPECT_EQ(dpt.f1, 0.0);

  fs::remove(run + "/points/dpt_unproj_full.ply");
  EXPECT_EQ(evaluate_run_clouds(run, gt, alignment, options).size(), 1u);
  EXPECT_TRUE(evaluate_run_clouds(run, {}, alignment, options).empty());  // nothing to compare with
}

std::vector<std::string> keys(const nlohmann::ordered_json& j) {
  std::vector<std::string> out;
  for (const auto& [k, v] : j.items()) out.push_back(k);
  return out;
}

TEST(RunEvaluation, JsonKeysOfficialAndExtended) {
  Evaluation e;
  PoseEvaluation& pose = e.pose.emplace();
  pose.ate.error = {0.5, 0.4, 0.3, 0.9, 3};
  pose.ate.alignment.scale = 2;
  pose.rpe = RpeResult{{0.1, 0.1, 0.1, 0.2, 2}, {1, 1, 1, 2, 2}, 1};
  e.video_dpt = DepthMetrics{0.25, 0.75, 1.25, 100, 2};
  PointCloudMetrics m;
  m.cd = 0.3;
  m.precision = 0.6;
  e.pointcloud = {{"point_head", m}, {"dpt_unproj", m}};

  const auto official = to_json(e, EvaluationKeys::Official);
  EXPECT_EQ(keys(official), (std::vector<std::string>{"pose", "video_dpt", "pointcloud"}));
  EXPECT_EQ(keys(official["pose"]), (std::vector<std::string>{"ate_rmse", "ate_mean", "ate_median", "num_pose_pairs",
                                                              "align_scale", "sim3_rotation", "sim3_translation"}));
  EXPECT_EQ(official["pose"]["ate_rmse"], 0.5);
  EXPECT_EQ(official["pose"]["num_pose_pairs"], 3);
  EXPECT_EQ(official["pose"]["sim3_rotation"], nlohmann::ordered_json::parse("[[1,0,0],[0,1,0],[0,0,1]]"));
  EXPECT_EQ(keys(official["video_dpt"]), (std::vector<std::string>{"abs_rel", "rel_delta", "rel_delta_threshold",
                                                                   "num_valid_pixels", "num_frames"}));
  EXPECT_EQ(keys(official["pointcloud"]), (std::vector<std::string>{"point_head", "dpt_unproj"}));
  EXPECT_EQ(keys(official["pointcloud"]["point_head"]),
            (std::vector<std::string>{"cd", "acc", "comp", "f1", "f1_threshold", "num_pred_points", "num_gt_points"}));

  const auto extended = to_json(e, EvaluationKeys::Extended);
  EXPECT_EQ(keys(extended["pose"]),
            (std::vector<std::string>{"ate_rmse", "ate_mean", "ate_median", "num_pose_pairs", "align_scale",
                                      "sim3_scale", "sim3_rotation", "sim3_translation", "ate_max", "rpe_trans_rmse",
                                      "rpe_trans_mean", "rpe_trans_median", "rpe_trans_max", "rpe_rot_deg_rmse",
                                      "rpe_rot_deg_mean", "rpe_rot_deg_median", "rpe_rot_deg_max", "rpe_delta_frames",
                                      "rpe_num_pairs"}));
  EXPECT_EQ(extended["pose"]["sim3_scale"], 2.0);
  EXPECT_EQ(extended["pose"]["rpe_num_pairs"], 2);
  EXPECT_EQ(keys(extended["pointcloud"]["dpt_unproj"]),
            (std::vector<std::string>{"cd", "acc", "comp", "precision", "recall", "f1", "f1_threshold",
                                      "num_pred_points", "num_gt_points"}));
  EXPECT_EQ(extended["pointcloud"]["dpt_unproj"]["precision"], 0.6);

  EXPECT_EQ(to_json(Evaluation{}, EvaluationKeys::Extended), nlohmann::ordered_json::object());
}

}  // namespace
