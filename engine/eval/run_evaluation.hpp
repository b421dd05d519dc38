#pragma once
// The evaluation of `longstream run` output folders, shared by `longstream eval` (one
// folder against a GT trajectory and cloud) and `eval --dataset` (every sequence of a
// dataset, GT from its layout): one result, one JSON form. Spec section 11; the dataset
// rules are ../shared/golden/eval_dataset/README.md section 4.
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/eval/depth_metrics.hpp"
#include "engine/eval/point_cloud_metrics.hpp"
#include "engine/eval/trajectory_files.hpp"
#include "engine/eval/trajectory_metrics.hpp"

namespace longstream::eval {

struct PoseEvaluation {
  std::vector<Vec3d> pred_centres, gt_centres;  // matched pairs; the prediction not yet aligned
  size_t num_predicted = 0;                     // predicted poses read, matched or not
  AteResult ate;
  std::optional<RpeResult> rpe;  // `longstream eval` only (no official metric)

  std::vector<Vec3d> aligned_prediction() const;  // pred_centres mapped by ate.alignment
};

struct BranchCloudMetrics {
  std::string branch;  // "point_head" or "dpt_unproj"
  PointCloudMetrics metrics;
};

struct Evaluation {
  std::optional<PoseEvaluation> pose;
  std::optional<DepthMetrics> video_dpt;      // `eval --dataset` only
  std::vector<BranchCloudMetrics> pointcloud;  // the branches that have a cloud, in branch order
};

// Which keys to_json writes. Official: the official eval.py's (the dataset evaluation's
// files, byte for byte). Extended (`longstream eval`): those plus sim3_scale, ate_max, the
// RPE and the clouds' precision and recall.
enum class EvaluationKeys { Official, Extended };

// {"pose", "video_dpt", "pointcloud"}, each only when present, keys in the official order.
nlohmann::ordered_json to_json(const Evaluation& evaluation, EvaluationKeys keys);

// The predicted world-to-camera poses of a run folder: OUT_DIR/poses/abs_pose.txt.
std::string run_pose_file(const std::string& run_dir);

// `longstream eval`: the run folder's poses against a GT trajectory, frames matched by
// index; camera centres from the c2w poses; ATE after Umeyama Sim(3) (SE(3) without
// align_scale) and RPE (delta 1) with the same alignment. Throws std::runtime_error when
// the folder has no poses or fewer than 3 frames match.
PoseEvaluation evaluate_run_trajectory(const std::string& run_dir, const std::string& gt_path,
                                       TrajectoryFormat gt_format, bool align_scale);

// The merged clouds of a run folder (points/<branch>_full.npy, else .ply; point_head with
// seed 0, dpt_unproj with seed 1), read as float32 as official, mapped by `alignment`, against
// `gt`. A branch without a file, or whose prepared clouds are empty, is left out.
std::vector<BranchCloudMetrics> evaluate_run_clouds(const std::string& run_dir, std::span<const Point3d> gt,
                                                    const Similarity& alignment, PointCloudOptions options);

}  // namespace longstream::eval
