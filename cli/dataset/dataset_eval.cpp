#include "cli/dataset/dataset_eval.hpp"

#include <cstdio>
#include <filesystem>

#include "cli/dataset/camera_yaml.hpp"
#include "cli/dataset/gt_maps.hpp"
#include "io/writers/trajectory_plot.hpp"
#include "engine/eval/camera_centre.hpp"
#include "engine/eval/gt_point_cloud.hpp"
#include "engine/eval/run_evaluation.hpp"

namespace longstream::cli {

namespace fs = std::filesystem;
using nlohmann::ordered_json;

namespace {

bool is_file(const std::string& p) {
  std::error_code ec;
  return fs::is_regular_file(p, ec);
}

std::string pred_depth_file(const std::string& pred_seq_dir, size_t i) {
  char name[32];
  std::snprintf(name, sizeof name, "frame_%06zu.npy", i);
  return (fs::path(pred_seq_dir) / "depth" / "dpt" / name).string();
}

// The sky mask of one image when its file exists, at `grid` (nearest resize if needed).
std::optional<eval::Map2D<uint8_t>> sky_mask(const std::string& pred_seq_dir, const SequenceFrames& f, size_t i) {
  const std::string path = sky_mask_file(pred_seq_dir, f.image_dir, f.images[i]);
  if (!is_file(path)) return std::nullopt;
  return read_grey_mask(path);
}

}  // namespace

ordered_json evaluate_dataset_sequence(const DatasetSequence& seq, const std::string& pred_seq_dir,
                                       const std::string& plot_path, const DatasetEvalSettings& s,
                                       std::vector<std::string>* notes) {
  auto note = [&](size_t missing, size_t of, const std::string& what) {
    if (notes && missing) notes->push_back(std::to_string(missing) + " of " + std::to_string(of) + " frames " + what);
  };
  if (!fs::is_directory(pred_seq_dir)) throw DatasetError("no predictions: " + pred_seq_dir + " is not a folder");
  const SequenceFrames frames = sequence_frames(seq, s.camera, s.stride, s.max_frames);
  const size_t n = frames.images.size();

  std::map<std::string, GtCamera> cameras;
  const auto camera_files = gt_camera_files(seq, frames.camera);
  if (camera_files) cameras = read_gt_cameras(camera_files->extri, camera_files->intri);
  const bool has_gt_pose = !cameras.empty();

  // Poses: predicted frame i <-> image i <-> its GT key.
  eval::Evaluation evaluation;
  const std::string pose_file = eval::run_pose_file(pred_seq_dir);
  if (has_gt_pose && is_file(pose_file)) {
    eval::PoseEvaluation pose;
    const auto predicted = eval::read_trajectory(pose_file, eval::TrajectoryFormat::W2C);
    pose.num_predicted = predicted.size();
    for (const auto& e : predicted) {
      if (e.index < 0 || size_t(e.index) >= n) continue;
      const auto it = cameras.find(frames.keys[size_t(e.index)]);
      if (it == cameras.end()) continue;
      const auto p = eval::camera_centre_true_inverse(e.w2c_R, e.w2c_t);
      const auto g = eval::camera_centre_true_inverse(it->second.R, it->second.t);
      if (!p) throw DatasetError(pose_file + ": frame " + std::to_string(e.index) + " has a singular rotation");
      if (!g) throw DatasetError(camera_files->extri + ": Rot_" + it->first + " is singular");
      pose.pred_centres.push_back(*p);
      pose.gt_centres.push_back(*g);
    }
    size_t with_gt = 0;
    for (const auto& key : frames.keys) with_gt += cameras.count(key);
    note(n - with_gt, n, "have no GT pose in " + camera_files->extri);
    if (pose.pred_centres.size() < 3)
      if (notes) notes->push_back("only " + std::to_string(pose.pred_centres.size()) +
                                  " predicted poses match GT (3 needed): no pose or point-cloud metrics");
    if (pose.pred_centres.size() >= 3) {
      pose.ate = eval::absolute_trajectory_error(pose.pred_centres, pose.gt_centres, s.align_scale);
      evaluation.pose = std::move(pose);
    }
  }

  // Video depth: GT and mask onto the prediction's grid, pooled over frames.
  const auto depth_root = gt_depth_root(seq, frames.camera);
  std::vector<std::optional<std::string>> depth_files(n);
  if (depth_root)
    for (size_t i = 0; i < n; ++i) depth_files[i] = gt_depth_file(*depth_root, frames.image_dir, frames.images[i]);
  eval::DepthMetricsAccumulator depth(s.depth_rel_delta_threshold);
  size_t no_gt_depth = 0, no_pred_depth = 0;
  for (size_t i = 0; i < n; ++i) {
    const std::string pred_path = pred_depth_file(pred_seq_dir, i);
    no_gt_depth += !depth_files[i];
    no_pred_depth += depth_files[i] && !is_file(pred_path);
    if (!depth_files[i] || !is_file(pred_path)) continue;
    const auto pred = read_depth_npy(pred_path);
    const eval::GridSize grid{pred.height, pred.width};
    const auto gt = eval::prepare_map_for_eval(read_depth_exr(*depth_files[i]), s.size, grid, s.patch_size);
    const auto mask = sky_mask(pred_seq_dir, frames, i);
    std::optional<eval::Map2D<uint8_t>> mask_on_grid;
    if (mask) mask_on_grid = eval::prepare_map_for_eval(*mask, s.size, grid, s.patch_size);
    depth.add_frame(pred, gt, mask_on_grid ? &*mask_on_grid : nullptr);
  }
  evaluation.video_dpt = depth.result();
  if (depth_root) note(no_gt_depth, n, "have no GT depth (.exr) in " + *depth_root);
  note(no_pred_depth, n, "with GT depth have no predicted depth in " + pred_seq_dir + "/depth/dpt");

  // Point clouds: GT from GT depth at its own resolution; predictions aligned with the
  // trajectory's similarity. Needs the pose alignment.
  if (const auto& pose = evaluation.pose) {
    eval::GtCloudBuilder gt_cloud((s.point_eval_max_points * s.point_eval_oversample_factor) / n);
    for (size_t i = 0; i < n; ++i) {
      const auto it = cameras.find(frames.keys[i]);
      if (!depth_files[i] || it == cameras.end() || !it->second.K) continue;
      const auto gt = read_depth_exr(*depth_files[i]);
      auto mask = sky_mask(pred_seq_dir, frames, i);
      if (mask && (mask->height != gt.height || mask->width != gt.width))
        mask = eval::resize_nearest(*mask, {gt.height, gt.width});
      const eval::Mat3d& K = *it->second.K;
      const eval::PinholeW2C cam{K[0], K[4], K[2], K[5], it->second.R, it->second.t};
      gt_cloud.add_frame(eval::depth_to_world_points(gt, mask ? &*mask : nullptr, cam));
    }
    const auto gt_points = eval::to_points3d(gt_cloud.points());
    eval::PointCloudOptions o;
    o.threshold = s.point_f1_threshold;
    o.max_points = s.point_eval_max_points;
    o.voxel_size = s.point_eval_voxel_size;
    if (!gt_points.empty())
      evaluation.pointcloud = eval::evaluate_run_clouds(pred_seq_dir, gt_points, pose->ate.alignment, o);
  }

  const bool has_gt_depth = evaluation.video_dpt.has_value() || !evaluation.pointcloud.empty();
  ordered_json out;
  out["sequence"] = seq.name;
  out["output_dir"] = pred_seq_dir;
  out["has_gt"] = has_gt_pose || has_gt_depth;
  out["has_gt_pose"] = has_gt_pose;
  out["has_gt_depth"] = has_gt_depth;
  if (!has_gt_pose && !has_gt_depth) {
    out["skipped"] = "missing_gt";
    return out;
  }
  out.update(eval::to_json(evaluation, eval::EvaluationKeys::Official));
  if (const auto& pose = evaluation.pose) {
    out["pose"]["traj_3d_plot"] = plot_path;
    if (!plot_path.empty()) {
      io::TrajectoryPlot plot;
      plot.ground_truth = pose->gt_centres;
      plot.prediction = pose->aligned_prediction();
      char title[128];
      std::snprintf(title, sizeof title, "%s: ATE RMSE %.4g (%s-aligned)", seq.name.c_str(), pose->ate.error.rmse,
                    s.align_scale ? "Sim3" : "SE3");
      plot.title = title;
      fs::create_directories(fs::path(plot_path).parent_path());
      io::write_trajectory_plot(plot_path, plot);
    }
  }
  return out;
}

ordered_json summarize_dataset_eval(const std::vector<ordered_json>& sequences) {
  auto count = [&](const char* key) {
    size_t c = 0;
    for (const auto& q : sequences) c += q.value(key, false) ? 1 : 0;
    return c;
  };
  // Unweighted mean over the sequences that have the value (null when none).
  auto mean = [&](const std::vector<std::string>& path) -> ordered_json {
    double sum = 0;
    size_t c = 0;
    for (const auto& q : sequences) {
      const ordered_json* v = &q;
      for (const auto& k : path) {
        if (!v->is_object() || !v->contains(k)) {
          v = nullptr;
          break;
        }
        v = &(*v)[k];
      }
      if (!v || !v->is_number()) continue;
      sum += v->get<double>();
      ++c;
    }
    return c ? ordered_json(sum / double(c)) : ordered_json(nullptr);
  };
  ordered_json s;
  s["num_sequences"] = sequences.size();
  s["num_sequences_with_gt"] = count("has_gt");
  s["num_sequences_with_pose_gt"] = count("has_gt_pose");
  s["num_sequences_with_depth_gt"] = count("has_gt_depth");
  s["ate_mean"] = mean({"pose", "ate_mean"});
  s["ate_rmse_mean"] = mean({"pose", "ate_rmse"});
  s["video_dpt_abs_rel_mean"] = mean({"video_dpt", "abs_rel"});
  s["video_dpt_rel_delta_mean"] = mean({"video_dpt", "rel_delta"});
  s["point_head_cd_mean"] = mean({"pointcloud", "point_head", "cd"});
  s["point_head_f1_mean"] = mean({"pointcloud", "point_head", "f1"});
  s["dpt_unproj_cd_mean"] = mean({"pointcloud", "dpt_unproj", "cd"});
  s["dpt_unproj_f1_mean"] = mean({"pointcloud", "dpt_unproj", "f1"});
  s["sequences"] = sequences;
  return s;
}

}  // namespace longstream::cli
