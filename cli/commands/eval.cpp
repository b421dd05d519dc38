// longstream eval: trajectory and point-cloud metrics of a `longstream run` output
// folder against ground truth (spec section 11, official longstream/eval/metrics.py).
//
// Poses: predicted w2c from OUT_DIR/poses/abs_pose.txt, camera centres -R^T t in
// float64 (the official evaluate.py inverts the 4x4 instead; the two differ by float32
// rounding, ~1e-7). Frames are matched by index (abs_pose.txt's i <-> the GT row / its
// own index for w2c files); fewer than 3 pairs is an error. ATE after Umeyama Sim(3)
// (SE(3) with --no-scale); RPE over consecutive matched frames (delta 1) after the
// same alignment. Points: the predicted merged clouds mapped with the pose alignment,
// then Chamfer / F1 as the official chamfer_and_f1.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <optional>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "io/options/args.hpp"
#include "cli/command_registry.hpp"
#include "cli/dataset/eval_dataset_command.hpp"
#include "io/formats/npy_file.hpp"
#include "io/formats/ply_file.hpp"
#include "io/writers/trajectory_plot.hpp"
#include "engine/eval/point_cloud_metrics.hpp"
#include "engine/eval/trajectory_files.hpp"
#include "engine/eval/trajectory_metrics.hpp"

namespace longstream::cli {

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// Number of values on the first data line: 8 tum, 12 kitti, 13 w2c.
eval::TrajectoryFormat detect_format(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot open ground truth " + path);
  std::string line;
  while (std::getline(in, line)) {
    const size_t first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    std::istringstream ls(line);
    size_t n = 0;
    std::string tok;
    while (ls >> tok) ++n;
    if (n == 8) return eval::TrajectoryFormat::Tum;
    if (n == 12) return eval::TrajectoryFormat::Kitti;
    if (n == 13) return eval::TrajectoryFormat::W2C;
    throw std::runtime_error(path + ": cannot tell the format from " + std::to_string(n) +
                             " values per line; pass --gt-format kitti|tum|w2c");
  }
  throw std::runtime_error("ground truth " + path + " has no poses");
}

std::vector<eval::Point3d> read_cloud(const std::string& path) {
  const std::string ext = fs::path(path).extension().string();
  if (ext == ".npy") {
    const io::NpyArray a = io::read_npy(path);
    if (a.values.size() % 3 != 0 || (!a.shape.empty() && a.shape.back() != 3))
      throw std::runtime_error(path + ": expected an N x 3 array");
    std::vector<eval::Point3d> out(a.values.size() / 3);
    for (size_t i = 0; i < out.size(); ++i) out[i] = {a.values[3 * i], a.values[3 * i + 1], a.values[3 * i + 2]};
    return out;
  }
  if (ext == ".ply") return eval::to_points3d(io::read_ply(path).xyz);
  throw std::runtime_error(path + ": point clouds must be .ply or .npy");
}

json stats_json(const eval::ErrorStats& s, const std::string& prefix) {
  return {{prefix + "rmse", s.rmse}, {prefix + "mean", s.mean}, {prefix + "median", s.median}, {prefix + "max", s.max}};
}

json similarity_json(const eval::AteResult& ate) {
  const auto& R = ate.alignment.R;
  return {{"ate_rmse", ate.error.rmse},
          {"ate_mean", ate.error.mean},
          {"ate_median", ate.error.median},
          {"num_pose_pairs", ate.error.count},
          {"align_scale", ate.align_scale},
          {"sim3_scale", ate.alignment.scale},
          {"sim3_rotation", {{R[0], R[1], R[2]}, {R[3], R[4], R[5]}, {R[6], R[7], R[8]}}},
          {"sim3_translation", {ate.alignment.t[0], ate.alignment.t[1], ate.alignment.t[2]}}};
}

int run_eval(int argc, char** argv) {
  for (int i = 0; i < argc; ++i)
    if (const std::string arg = argv[i]; arg == "--dataset" || arg.rfind("--dataset=", 0) == 0 || arg == "--img-path" ||
                                         arg.rfind("--img-path=", 0) == 0)
      return run_eval_dataset(argc, argv);
  io::ArgParser p("longstream eval", "Evaluate a `longstream run` output folder against ground truth: ATE "
                                 "(Umeyama Sim(3), or SE(3) with --no-scale), RPE (delta 1 frame), and "
                                 "Chamfer distance / F1 of the merged point clouds. With --dataset META_ROOT --pred OUTPUT_ROOT: "
                                 "every sequence of a dataset, every official metric (see "
                                 "`longstream eval --dataset X --help`).");
  p.option("--pred", "OUT_DIR", "output folder of `longstream run` (reads poses/abs_pose.txt)", true);
  p.option("--gt", "FILE", "ground-truth trajectory", true);
  p.option("--gt-format", "kitti|tum|w2c",
           "kitti: 12 values c2w; tum: t tx ty tz qx qy qz qw (c2w); w2c: like abs_pose.txt", false,
           "from the number of values per line");
  p.flag("--no-scale", "SE(3) alignment (no scale) instead of Sim(3)");
  p.option("--gt-points", "FILE", "ground-truth point cloud (.ply or .npy, world frame of --gt)");
  p.option("--threshold", "METRES", "F1 distance threshold", false, "0.25");
  p.option("--max-points", "N", "random subset of each cloud above N points (0: none)", false, "100000");
  p.option("--voxel-size", "METRES", "voxel filter before the metrics", false, "off");
  p.option("--json", "OUT.json", "write the results as JSON");
  p.option("--plot", "OUT.png", "write a top-down trajectory plot");
  const io::ParsedArgs a = p.parse(argc, argv);

  const std::string pred_dir = a.get("--pred");
  const std::string pred_path = (fs::path(pred_dir) / "poses" / "abs_pose.txt").string();
  if (!fs::exists(pred_path)) throw std::runtime_error("no predicted poses: " + pred_path + " does not exist");
  const std::string gt_path = a.get("--gt");
  eval::TrajectoryFormat gt_format;
  try {
    gt_format = a.has("--gt-format") ? eval::parse_trajectory_format(a.get("--gt-format")) : detect_format(gt_path);
  } catch (const std::invalid_argument& e) {
    throw io::UsageError(e.what(), p.usage());
  }
  const bool align_scale = !a.has("--no-scale");
  const double threshold = a.get_double("--threshold", 0.25);
  const long long max_points = a.get_int("--max-points", 100000);
  if (!(threshold > 0)) throw io::UsageError("--threshold must be > 0", p.usage());
  if (max_points < 0) throw io::UsageError("--max-points must be >= 0", p.usage());
  std::optional<double> voxel;
  if (a.has("--voxel-size")) {
    voxel = a.get_double("--voxel-size", 0);
    if (!(*voxel > 0)) throw io::UsageError("--voxel-size must be > 0", p.usage());
  }

  const auto pred = eval::read_trajectory(pred_path, eval::TrajectoryFormat::W2C);
  const auto gt = eval::read_trajectory(gt_path, gt_format);
  std::map<int64_t, const eval::TrajectoryEntry*> gt_by_index;
  for (const auto& e : gt) gt_by_index[e.index] = &e;
  std::vector<eval::PoseC2W> pred_poses, gt_poses;
  std::vector<eval::Vec3d> pred_centres, gt_centres;
  for (const auto& e : pred) {
    auto it = gt_by_index.find(e.index);
    if (it == gt_by_index.end()) continue;
    pred_poses.push_back(e.c2w);
    gt_poses.push_back(it->second->c2w);
    pred_centres.push_back(e.c2w.position);
    gt_centres.push_back(it->second->c2w.position);
  }
  if (pred_centres.size() < 3)
    throw std::runtime_error("only " + std::to_string(pred_centres.size()) + " predicted frames (of " +
                             std::to_string(pred.size()) + ") have ground truth; at least 3 are needed");

  const eval::AteResult ate = eval::absolute_trajectory_error(pred_centres, gt_centres, align_scale);
  const eval::RpeResult rpe = eval::relative_pose_error(pred_poses, gt_poses, ate.alignment);
  json pose = similarity_json(ate);
  pose["ate_max"] = ate.error.max;
  pose.update(stats_json(rpe.translation, "rpe_trans_"));
  pose.update(stats_json(rpe.rotation_deg, "rpe_rot_deg_"));
  pose["rpe_delta_frames"] = rpe.delta;
  pose["rpe_num_pairs"] = rpe.translation.count;
  json result = {{"pred", pred_dir}, {"gt", gt_path}, {"pose", pose}};

  std::printf("poses: %zu matched of %zu predicted\n", pred_centres.size(), pred.size());
  std::printf("ATE (%s): rmse %.6g  mean %.6g  median %.6g  (scale %.6g)\n", align_scale ? "Sim(3)" : "SE(3)",
              ate.error.rmse, ate.error.mean, ate.error.median, ate.alignment.scale);
  std::printf("RPE (delta 1): trans rmse %.6g  rot rmse %.6g deg\n", rpe.translation.rmse, rpe.rotation_deg.rmse);

  if (a.has("--gt-points")) {
    const auto gt_cloud = read_cloud(a.get("--gt-points"));
    json clouds = json::object();
    for (const auto& [branch, seed] : {std::pair<std::string, uint64_t>{"point_head", 0}, {"dpt_unproj", 1}}) {
      std::string path;
      for (const char* ext : {".npy", ".ply"}) {
        const fs::path candidate = fs::path(pred_dir) / "points" / (branch + "_full" + ext);
        if (fs::exists(candidate)) {
          path = candidate.string();
          break;
        }
      }
      if (path.empty()) continue;
      auto cloud = read_cloud(path);
      for (auto& q : cloud) q = ate.alignment.apply(q);
      eval::PointCloudOptions opt;
      opt.threshold = threshold;
      if (max_points > 0) opt.max_points = size_t(max_points);
      opt.voxel_size = voxel;
      opt.seed = seed;
      const auto m = eval::chamfer_and_f1(cloud, gt_cloud, opt);
      if (!m) continue;
      clouds[branch] = {{"cd", m->cd},
                        {"acc", m->acc},
                        {"comp", m->comp},
                        {"precision", m->precision},
                        {"recall", m->recall},
                        {"f1", m->f1},
                        {"f1_threshold", m->threshold},
                        {"num_pred_points", m->num_pred},
                        {"num_gt_points", m->num_gt}};
      std::printf("%s: chamfer %.6g (acc %.6g, comp %.6g)  F1@%g %.4f\n", branch.c_str(), m->cd, m->acc, m->comp,
                  threshold, m->f1);
    }
    if (clouds.empty())
      throw std::runtime_error("--gt-points given but " + pred_dir +
                               "/points has no usable point_head_full / dpt_unproj_full cloud");
    result["pointcloud"] = clouds;
  }

  if (a.has("--plot")) {
    io::TrajectoryPlot plot;
    plot.ground_truth = gt_centres;
    for (const auto& c : pred_centres) plot.prediction.push_back(ate.alignment.apply(c));
    char title[128];
    std::snprintf(title, sizeof(title), "ATE RMSE %.4g (%s-aligned)", ate.error.rmse, align_scale ? "Sim3" : "SE3");
    plot.title = title;
    io::write_trajectory_plot(a.get("--plot"), plot);
    result["plot"] = a.get("--plot");
  }
  if (a.has("--json")) {
    const std::string path = a.get("--json");
    std::ofstream out(path, std::ios::trunc);
    if (!out) throw std::runtime_error("cannot write " + path);
    out << result.dump(2) << "\n";
    if (!out) throw std::runtime_error("write failed: " + path);
  }
  return 0;
}

const CommandRegistration kRegistration("eval", "trajectory (ATE, RPE) and point-cloud metrics against ground truth",
                                        run_eval);

}  // namespace
}  // namespace longstream::cli
