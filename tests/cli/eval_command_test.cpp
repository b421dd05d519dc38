// `longstream eval` end to end (the built binary as a subprocess) on files written
// from tiny_io's eval/ tensors: it must reproduce the official references (README
// section 6) to 1e-12 relative.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "io/formats/npy_file.hpp"
#include "io/formats/pose_text_files.hpp"
#include "io/formats/python_float.hpp"
#include "engine/pose/camera.hpp"
#include "tests/support/cli_runner.hpp"
#include "tests/support/golden.hpp"
#include "tests/support/param_names.hpp"

namespace {

namespace fs = std::filesystem;
using namespace longstream;
using io::python_float_repr;
using longstream::testing::golden_file;

using RunResult = longstream::testing::CliResult;

RunResult run_cli(const std::string& args, const std::string& dir) {
  return longstream::testing::run_longstream("eval " + args, dir);
}

std::vector<pose::CameraW2C> cameras(const std::string& name) {
  const auto e = golden_file("tiny_io.safetensors").to_f32(name);
  std::vector<pose::CameraW2C> out;
  for (size_t i = 0; i < e.size() / 12; ++i) out.push_back(pose::CameraW2C::from_3x4(&e[12 * i]));
  return out;
}

// A run output folder holding only poses/ (the stored extrinsics as abs_pose.txt).
std::string write_pred_dir(const std::string& dir, const std::vector<pose::CameraW2C>& cams) {
  fs::create_directories(dir + "/poses");
  io::PoseTextWriter w;
  w.open(dir + "/poses");
  for (size_t i = 0; i < cams.size(); ++i) {
    io::FrameResult f;
    f.index = int64_t(i);
    f.timestamp = double(i);
    f.w2c = cams[i];
    w.add(f);
  }
  w.close();
  return dir;
}

void write_gt(const std::string& path, const std::vector<pose::CameraW2C>& cams, const std::string& format) {
  std::ofstream out(path);
  for (size_t i = 0; i < cams.size(); ++i) {
    const auto c2w = pose::camera_to_world(cams[i]);
    if (format == "w2c") {
      out << i;
      for (float v : cams[i].R) out << ' ' << python_float_repr(v);
      for (float v : cams[i].t) out << ' ' << python_float_repr(v);
    } else if (format == "kitti") {
      for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 3; ++c) out << (r || c ? " " : "") << python_float_repr(c2w.R[3 * r + c]);
        out << ' ' << python_float_repr(c2w.position[r]);
      }
    } else {
      const auto q = pose::mat_to_quat(c2w.R);
      out << i << ' ' << python_float_repr(c2w.position[0]) << ' ' << python_float_repr(c2w.position[1]) << ' '
          << python_float_repr(c2w.position[2]) << ' ' << python_float_repr(q.x) << ' ' << python_float_repr(q.y)
          << ' ' << python_float_repr(q.z) << ' ' << python_float_repr(q.w);
    }
    out << '\n';
  }
}

nlohmann::json read_json(const std::string& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}

double golden_scalar(const std::string& name) { return golden_file("tiny_io.safetensors").to_f64(name).at(0); }

void expect_rel(double actual, double expected, const std::string& label) {
  EXPECT_LE(std::fabs(actual - expected), 1e-12 * std::fabs(expected)) << label << ": " << actual << " vs " << expected;
}

class EvalCommandFormats : public ::testing::TestWithParam<const char*> {};

TEST_P(EvalCommandFormats, ReproducesOfficialAte) {
  const std::string format = GetParam();
  const std::string dir = longstream::testing::temp_dir("eval_cmd_" + format);
  const std::string pred = write_pred_dir(dir + "/run", cameras("stream_causal/extrinsics_w2c"));
  write_gt(dir + "/gt.txt", cameras("eval/gt_extrinsics_w2c"), format);

  RunResult r = run_cli("--pred " + pred + " --gt " + dir + "/gt.txt --gt-format " + format + " --json " + dir +
                            "/sim3.json --plot " + dir + "/traj.png",
                        dir);
  ASSERT_EQ(r.code, 0) << r.err;
  const auto sim3 = read_json(dir + "/sim3.json")["pose"];
  expect_rel(sim3["ate_rmse"].get<double>(), golden_scalar("eval/ate_sim3/ate_rmse"), "sim3 ate_rmse");
  expect_rel(sim3["ate_mean"].get<double>(), golden_scalar("eval/ate_sim3/ate_mean"), "sim3 ate_mean");
  expect_rel(sim3["ate_median"].get<double>(), golden_scalar("eval/ate_sim3/ate_median"), "sim3 ate_median");
  expect_rel(sim3["sim3_scale"].get<double>(), golden_scalar("eval/ate_sim3/sim3_scale"), "sim3 scale");
  EXPECT_EQ(sim3["num_pose_pairs"], 20);
  EXPECT_EQ(sim3["rpe_num_pairs"], 19);
  EXPECT_GT(sim3["rpe_trans_rmse"].get<double>(), 0.0);

  r = run_cli("--pred " + pred + " --gt " + dir + "/gt.txt --gt-format " + format + " --no-scale --json " + dir +
                  "/se3.json",
              dir);
  ASSERT_EQ(r.code, 0) << r.err;
  const auto se3 = read_json(dir + "/se3.json")["pose"];
  expect_rel(se3["ate_rmse"].get<double>(), golden_scalar("eval/ate_se3/ate_rmse"), "se3 ate_rmse");
  EXPECT_EQ(se3["sim3_scale"].get<double>(), 1.0);
  EXPECT_EQ(se3["align_scale"], false);

  // Without --gt-format the format is told from the values per line.
  r = run_cli("--pred " + pred + " --gt " + dir + "/gt.txt --json " + dir + "/auto.json", dir);
  ASSERT_EQ(r.code, 0) << r.err;
  expect_rel(read_json(dir + "/auto.json")["pose"]["ate_rmse"].get<double>(), golden_scalar("eval/ate_sim3/ate_rmse"), "auto");
}

INSTANTIATE_TEST_SUITE_P(Gt, EvalCommandFormats, ::testing::Values("w2c", "kitti", "tum"),
                         longstream::testing::StringParamName());

TEST(EvalCommand, PlotShowsBothTrajectories) {
  const std::string dir = longstream::testing::temp_dir("eval_cmd_plot");
  const std::string pred = write_pred_dir(dir + "/run", cameras("stream_causal/extrinsics_w2c"));
  write_gt(dir + "/gt.txt", cameras("eval/gt_extrinsics_w2c"), "kitti");
  const RunResult r = run_cli("--pred " + pred + " --gt " + dir + "/gt.txt --plot " + dir + "/traj.png", dir);
  ASSERT_EQ(r.code, 0) << r.err;
  const cv::Mat img = cv::imread(dir + "/traj.png", cv::IMREAD_COLOR);
  ASSERT_EQ(img.rows, 800);
  ASSERT_EQ(img.cols, 800);
  int blue = 0, red = 0;
  for (int p = 0; p < img.rows * img.cols; ++p) {
    const uint8_t* px = img.data + 3 * p;
    if (px[0] == 180 && px[1] == 119 && px[2] == 31) ++blue;
    if (px[0] == 40 && px[1] == 39 && px[2] == 214) ++red;
  }
  EXPECT_GT(blue, 200);
  EXPECT_GT(red, 200);
}

TEST(EvalCommand, ChamferAndF1FromRunPointClouds) {
  const std::string dir = longstream::testing::temp_dir("eval_cmd_points");
  // Prediction = ground truth trajectory, so the pose alignment is the identity (to
  // float64 rounding) and the clouds are compared as stored.
  const auto gt_cams = cameras("eval/gt_extrinsics_w2c");
  const std::string pred = write_pred_dir(dir + "/run", gt_cams);
  write_gt(dir + "/gt.txt", gt_cams, "w2c");
  const auto& io = golden_file("tiny_io.safetensors");
  fs::create_directories(pred + "/points");
  io::write_npy_f32(pred + "/points/point_head_full.npy", {300, 3}, io.to_f32("eval/points_pred"));
  io::write_npy_f32(dir + "/gt_points.npy", {400, 3}, io.to_f32("eval/points_gt"));
  for (bool voxel : {false, true}) {
    const std::string p = voxel ? "eval/chamfer_voxel0.2/" : "eval/chamfer/";
    const RunResult r = run_cli("--pred " + pred + " --gt " + dir + "/gt.txt --gt-points " + dir +
                                    "/gt_points.npy --json " + dir + "/m.json" + (voxel ? " --voxel-size 0.2" : ""),
                                dir);
    ASSERT_EQ(r.code, 0) << r.err;
    const auto j = read_json(dir + "/m.json");
    EXPECT_LT(j["pose"]["ate_rmse"].get<double>(), 1e-12);
    const auto m = j["pointcloud"]["point_head"];
    expect_rel(m["cd"].get<double>(), golden_scalar(p + "cd"), p + "cd");
    expect_rel(m["acc"].get<double>(), golden_scalar(p + "acc"), p + "acc");
    expect_rel(m["comp"].get<double>(), golden_scalar(p + "comp"), p + "comp");
    expect_rel(m["f1"].get<double>(), golden_scalar(p + "f1"), p + "f1");
    EXPECT_EQ(m["num_pred_points"].get<double>(), golden_scalar(p + "num_pred_points"));
    EXPECT_EQ(m["num_gt_points"].get<double>(), golden_scalar(p + "num_gt_points"));
    EXPECT_FALSE(j["pointcloud"].contains("dpt_unproj"));
  }
}

TEST(EvalCommand, BadInputGivesOneLineAndNonZeroExit) {
  const std::string dir = longstream::testing::temp_dir("eval_cmd_bad");
  const auto cams = cameras("eval/gt_extrinsics_w2c");
  const std::string pred = write_pred_dir(dir + "/run", cams);
  write_gt(dir + "/gt.txt", cams, "kitti");

  RunResult r = run_cli("--pred " + dir + "/nowhere --gt " + dir + "/gt.txt", dir);
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("abs_pose.txt"), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;

  r = run_cli("--pred " + pred + " --gt " + dir + "/gt.txt --gt-format csv", dir);
  EXPECT_EQ(r.code, 2) << r.err;

  r = run_cli("--pred " + pred + " --gt " + dir + "/missing.txt --gt-format kitti", dir);
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("missing.txt"), std::string::npos) << r.err;

  std::ofstream(dir + "/two.txt") << "1 0 0 0 0 1 0 0 0 0 1 0\n1 0 0 1 0 1 0 0 0 0 1 0\n";
  r = run_cli("--pred " + pred + " --gt " + dir + "/two.txt", dir);
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("at least 3"), std::string::npos) << r.err;

  r = run_cli("--pred " + pred + " --gt " + dir + "/gt.txt --gt-points " + dir + "/gt.txt", dir);
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find(".ply or .npy"), std::string::npos) << r.err;

  std::ofstream(dir + "/pts.npy") << "garbage";
  r = run_cli("--pred " + pred + " --gt " + dir + "/gt.txt --gt-points " + dir + "/pts.npy", dir);
  EXPECT_EQ(r.code, 1);

  r = run_cli("--help", dir);
  EXPECT_EQ(r.code, 0);
}

}  // namespace
