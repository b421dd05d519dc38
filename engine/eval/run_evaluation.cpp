#include "engine/eval/run_evaluation.hpp"

#include <cstdint>
#include <filesystem>
#include <map>
#include <stdexcept>
#include <utility>

#include "engine/eval/point_cloud_file.hpp"

namespace longstream::eval {

namespace fs = std::filesystem;
using nlohmann::ordered_json;

namespace {

void add_stats(ordered_json& j, const std::string& prefix, const ErrorStats& s) {
  j[prefix + "rmse"] = s.rmse;
  j[prefix + "mean"] = s.mean;
  j[prefix + "median"] = s.median;
  j[prefix + "max"] = s.max;
}

ordered_json pose_json(const PoseEvaluation& p, EvaluationKeys keys) {
  const bool extended = keys == EvaluationKeys::Extended;
  const Similarity& a = p.ate.alignment;
  ordered_json j;
  j["ate_rmse"] = p.ate.error.rmse;
  j["ate_mean"] = p.ate.error.mean;
  j["ate_median"] = p.ate.error.median;
  j["num_pose_pairs"] = p.ate.error.count;
  j["align_scale"] = p.ate.align_scale;
  if (extended) j["sim3_scale"] = a.scale;
  j["sim3_rotation"] = ordered_json::array({ordered_json::array({a.R[0], a.R[1], a.R[2]}),
                                            ordered_json::array({a.R[3], a.R[4], a.R[5]}),
                                            ordered_json::array({a.R[6], a.R[7], a.R[8]})});
  j["sim3_translation"] = ordered_json::array({a.t[0], a.t[1], a.t[2]});
  if (!extended) return j;
  j["ate_max"] = p.ate.error.max;
  if (p.rpe) {
    add_stats(j, "rpe_trans_", p.rpe->translation);
    add_stats(j, "rpe_rot_deg_", p.rpe->rotation_deg);
    j["rpe_delta_frames"] = p.rpe->delta;
    j["rpe_num_pairs"] = p.rpe->translation.count;
  }
  return j;
}

ordered_json cloud_json(const PointCloudMetrics& m, EvaluationKeys keys) {
  ordered_json j;
  j["cd"] = m.cd;
  j["acc"] = m.acc;
  j["comp"] = m.comp;
  if (keys == EvaluationKeys::Extended) {
    j["precision"] = m.precision;
    j["recall"] = m.recall;
  }
  j["f1"] = m.f1;
  j["f1_threshold"] = m.threshold;
  j["num_pred_points"] = m.num_pred;
  j["num_gt_points"] = m.num_gt;
  return j;
}

// The official order of candidates: .npy, then .ply (.npz is not read here).
std::optional<std::string> merged_cloud_file(const std::string& run_dir, const std::string& branch) {
  for (const char* ext : {".npy", ".ply"}) {
    const fs::path p = fs::path(run_dir) / "points" / (branch + "_full" + ext);
    std::error_code ec;
    if (fs::is_regular_file(p, ec)) return p.string();
  }
  return std::nullopt;
}

Point3d rounded_to_float32(const Point3d& p) { return {double(float(p[0])), double(float(p[1])), double(float(p[2]))}; }

}  // namespace

std::vector<Vec3d> PoseEvaluation::aligned_prediction() const {
  std::vector<Vec3d> out;
  out.reserve(pred_centres.size());
  for (const auto& c : pred_centres) out.push_back(ate.alignment.apply(c));
  return out;
}

ordered_json to_json(const Evaluation& evaluation, EvaluationKeys keys) {
  ordered_json j = ordered_json::object();
  if (evaluation.pose) j["pose"] = pose_json(*evaluation.pose, keys);
  if (const auto& d = evaluation.video_dpt)
    j["video_dpt"] = {{"abs_rel", d->abs_rel},
                      {"rel_delta", d->rel_delta},
                      {"rel_delta_threshold", d->threshold},
                      {"num_valid_pixels", d->num_valid_pixels},
                      {"num_frames", d->num_frames}};
  if (!evaluation.pointcloud.empty()) {
    ordered_json clouds;
    for (const auto& c : evaluation.pointcloud) clouds[c.branch] = cloud_json(c.metrics, keys);
    j["pointcloud"] = clouds;
  }
  return j;
}

std::string run_pose_file(const std::string& run_dir) {
  return (fs::path(run_dir) / "poses" / "abs_pose.txt").string();
}

PoseEvaluation evaluate_run_trajectory(const std::string& run_dir, const std::string& gt_path,
                                       TrajectoryFormat gt_format, bool align_scale) {
  const std::string pred_path = run_pose_file(run_dir);
  if (!fs::exists(pred_path)) throw std::runtime_error("no predicted poses: " + pred_path + " does not exist");
  const auto pred = read_trajectory(pred_path, TrajectoryFormat::W2C);
  const auto gt = read_trajectory(gt_path, gt_format);
  std::map<int64_t, const TrajectoryEntry*> gt_by_index;
  for (const auto& e : gt) gt_by_index[e.index] = &e;
  PoseEvaluation out;
  out.num_predicted = pred.size();
  std::vector<PoseC2W> pred_poses, gt_poses;
  for (const auto& e : pred) {
    const auto it = gt_by_index.find(e.index);
    if (it == gt_by_index.end()) continue;
    pred_poses.push_back(e.c2w);
    gt_poses.push_back(it->second->c2w);
    out.pred_centres.push_back(e.c2w.position);
    out.gt_centres.push_back(it->second->c2w.position);
  }
  if (out.pred_centres.size() < 3)
    throw std::runtime_error("only " + std::to_string(out.pred_centres.size()) + " predicted frames (of " +
                             std::to_string(pred.size()) + ") have ground truth; at least 3 are needed");
  out.ate = absolute_trajectory_error(out.pred_centres, out.gt_centres, align_scale);
  out.rpe = relative_pose_error(pred_poses, gt_poses, out.ate.alignment);
  return out;
}

std::vector<BranchCloudMetrics> evaluate_run_clouds(const std::string& run_dir, std::span<const Point3d> gt,
                                                    const Similarity& alignment, PointCloudOptions options) {
  std::vector<BranchCloudMetrics> out;
  for (const auto& [branch, seed] : {std::pair<std::string, uint64_t>{"point_head", 0}, {"dpt_unproj", 1}}) {
    const auto file = merged_cloud_file(run_dir, branch);
    if (!file) continue;
    auto pred = read_point_cloud(*file);
    for (auto& p : pred) p = alignment.apply(rounded_to_float32(p));
    options.seed = seed;  // its ground truth: seed + 1, as official
    if (const auto m = chamfer_and_f1(pred, gt, options)) out.push_back({branch, *m});
  }
  return out;
}

}  // namespace longstream::eval
