// longstream eval: trajectory and point-cloud metrics of a `longstream run` output
// folder against ground truth (spec section 11, official longstream/eval/metrics.py).
//
// Poses: predicted w2c from OUT_DIR/poses/abs_pose.txt, camera centres -R^T t in
// float64 (the official evaluate.py inverts the 4x4 instead; the two differ by float32
// rounding, ~1e-7). Frames are matched by index (abs_pose.txt's i <-> the GT row / its
// own index for w2c files); fewer than 3 pairs is an error. ATE after Umeyama Sim(3)
// (SE(3) with --no-scale); RPE over consecutive matched frames (delta 1) after the
// same alignment. Points: the predicted merged clouds mapped with the pose alignment,
// then Chamfer / F1 as the official chamfer_and_f1. The evaluation itself is
// engine/eval/run_evaluation.* (shared with `eval --dataset`); this file reads the options
// and writes the report, the plot and the JSON.
#include <cstdio>
#include <fstream>
#include <optional>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "io/options/args.hpp"
#include "cli/command_registry.hpp"
#include "cli/dataset/eval_dataset_command.hpp"
#include "io/writers/trajectory_plot.hpp"
#include "engine/eval/point_cloud_file.hpp"
#include "engine/eval/run_evaluation.hpp"

namespace longstream::cli {

namespace {

using nlohmann::json;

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
  const std::string gt_path = a.get("--gt");
  eval::TrajectoryFormat gt_format;
  try {
    gt_format = a.has("--gt-format") ? eval::parse_trajectory_format(a.get("--gt-format"))
                                     : eval::detect_trajectory_format(gt_path);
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

  eval::Evaluation evaluation;
  const auto& pose = evaluation.pose.emplace(eval::evaluate_run_trajectory(pred_dir, gt_path, gt_format, align_scale));
  const eval::AteResult& ate = pose.ate;
  std::printf("poses: %zu matched of %zu predicted\n", pose.pred_centres.size(), pose.num_predicted);
  std::printf("ATE (%s): rmse %.6g  mean %.6g  median %.6g  (scale %.6g)\n", align_scale ? "Sim(3)" : "SE(3)",
              ate.error.rmse, ate.error.mean, ate.error.median, ate.alignment.scale);
  std::printf("RPE (delta 1): trans rmse %.6g  rot rmse %.6g deg\n", pose.rpe->translation.rmse,
              pose.rpe->rotation_deg.rmse);

  if (a.has("--gt-points")) {
    const auto gt_cloud = eval::read_point_cloud(a.get("--gt-points"));
    eval::PointCloudOptions opt;
    opt.threshold = threshold;
    if (max_points > 0) opt.max_points = size_t(max_points);
    opt.voxel_size = voxel;
    evaluation.pointcloud = eval::evaluate_run_clouds(pred_dir, gt_cloud, ate.alignment, opt);
    if (evaluation.pointcloud.empty())
      throw std::runtime_error("--gt-points given but " + pred_dir +
                               "/points has no usable point_head_full / dpt_unproj_full cloud");
    for (const auto& [branch, m] : evaluation.pointcloud)
      std::printf("%s: chamfer %.6g (acc %.6g, comp %.6g)  F1@%g %.4f\n", branch.c_str(), m.cd, m.acc, m.comp,
                  threshold, m.f1);
  }

  // Sorted keys (a plain json object), as this command has always written them.
  json result = {{"pred", pred_dir}, {"gt", gt_path}};
  result.update(json(eval::to_json(evaluation, eval::EvaluationKeys::Extended)));
  if (a.has("--plot")) {
    io::TrajectoryPlot plot;
    plot.ground_truth = pose.gt_centres;
    plot.prediction = pose.aligned_prediction();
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

// --dataset switches to the whole-dataset options (cli/dataset/eval_dataset_command.*).
const CommandRegistration kRegistration("eval", "trajectory (ATE, RPE) and point-cloud metrics against ground truth",
                                        run_eval, {"--dataset=."});

}  // namespace
}  // namespace longstream::cli
