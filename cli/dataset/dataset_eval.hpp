#pragma once
// `longstream eval --dataset`: the official evaluation (eval.py / evaluate_predictions_cfg)
// of a whole dataset: per sequence Sim(3)-aligned ATE, pooled video-depth AbsRel and
// delta (GT depth, sky masks), Chamfer / F1 against clouds built from GT depth; then the
// summary over sequences. Every rule follows ../shared/golden/eval_dataset/README.md
// section 4; docs/evaluation.md describes it.
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "cli/dataset/dataset_layout.hpp"

namespace longstream::cli {

struct DatasetEvalSettings {
  int size = 518;                          // the official data.size (model long side)
  int patch_size = 14;
  std::string camera;                      // data.camera ("" = the first)
  size_t stride = 1;                       // data.stride
  size_t max_frames = 0;                   // data.max_frames (0 = all)
  bool align_scale = true;                 // evaluation.align_scale
  double depth_rel_delta_threshold = 1.25;
  double point_f1_threshold = 0.25;
  size_t point_eval_max_points = 100000;
  size_t point_eval_oversample_factor = 4;
  std::optional<double> point_eval_voxel_size;
};

// Evaluates one sequence against the predictions in pred_seq_dir (pred_root/<name>),
// returning the official per-sequence object (keys in the official order). `plot_path`
// is recorded as pose.traj_3d_plot and written there (top-down plot) when not empty.
// Frames the official code skips silently (no GT pose, no GT depth, no predicted depth)
// are counted in `notes` (one line each) when given. Throws DatasetError (or
// std::runtime_error) for a bad sequence.
nlohmann::ordered_json evaluate_dataset_sequence(const DatasetSequence& seq, const std::string& pred_seq_dir,
                                                 const std::string& plot_path, const DatasetEvalSettings& s,
                                                 std::vector<std::string>* notes = nullptr);

// The official summary.json: counts, unweighted means over the sequences that have each
// value (null when none), and the per-sequence objects.
nlohmann::ordered_json summarize_dataset_eval(const std::vector<nlohmann::ordered_json>& sequences);

}  // namespace longstream::cli
