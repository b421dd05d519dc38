#include "cli/dataset/eval_dataset_command.hpp"

#include <cstdio>
#include <filesystem>
#include <iostream>

#include "io/options/args.hpp"
#include "cli/dataset/dataset_eval.hpp"
#include "io/formats/python_json.hpp"

namespace longstream::cli {

namespace fs = std::filesystem;
using nlohmann::ordered_json;

namespace {

io::ArgParser make_parser() {
  io::ArgParser p("longstream eval",
              "Evaluate the predictions of a whole dataset as the official eval.py does: per sequence the\n"
              "Sim(3)-aligned ATE, video-depth AbsRel and delta (GT depth, sky masks from the predictions'\n"
              "sky_masks/), Chamfer distance and F1 against clouds built from GT depth; written as\n"
              "OUTPUT/metrics/<seq>.json and OUTPUT/summary.json (with OUTPUT/plots/<seq>_traj_3d.png).");
  p.option("--dataset", "META_ROOT", "dataset in the official layout (data_roots.txt, <seq>/images/<camera>/, GT)")
      .option("--img-path", "META_ROOT", "the official name of --dataset")
      .option("--pred", "OUTPUT_ROOT", "predictions: one output folder per sequence, OUTPUT_ROOT/<seq>/")
      .option("--output-root", "OUTPUT_ROOT", "the official name of --pred")
      .option("--output", "DIR", "where metrics/, summary.json and plots/ go", false, "OUTPUT_ROOT, as official")
      .option("--size", "N", "the model's long side the predictions were made at (official data.size)", false, "518")
      .option("--camera", "NAME", "camera folder images/<NAME>/ (official data.camera)", false, "the first")
      .option("--stride", "N", "every N-th image, as the run used (official data.stride)", false, "1")
      .option("--max-frames", "N", "the first N images after the stride (0 = all)", false, "0")
      .option("--data-roots-file", "NAME", "sequence list in META_ROOT", false, "data_roots.txt")
      .flag("--no-align-scale", "SE(3) instead of Sim(3) alignment for ATE and clouds")
      .option("--depth-rel-delta-threshold", "T", "delta accuracy: max(p/g, g/p) < T", false, "1.25")
      .option("--point-f1-threshold", "METRES", "F1 distance threshold", false, "0.25")
      .option("--eval-max-points", "N", "random subset of each cloud above N points; GT budget per frame", false,
              "100000")
      .option("--eval-oversample-factor", "N", "GT cloud: N * max-points // frames points per frame", false, "4")
      .option("--eval-voxel-size", "METRES", "voxel filter before the subset", false, "off")
      .flag("--no-plots", "do not write plots/<seq>_traj_3d.png")
      .flag("--overwrite", "replace an earlier evaluation's metrics/ and summary.json in the output folder")
      .flag("--quiet", "no per-sequence lines");
  return p;
}

double positive(const io::ParsedArgs& a, const std::string& name, double fallback) {
  const double v = a.get_double(name, fallback);
  if (!(v > 0)) throw io::UsageError(name + " must be > 0", a.usage());
  return v;
}

size_t count_at_least(const io::ParsedArgs& a, const std::string& name, long long fallback, long long min) {
  const long long v = a.get_int(name, fallback);
  if (v < min) throw io::UsageError(name + " must be >= " + std::to_string(min), a.usage());
  return size_t(v);
}

// Python's os.path.join for a relative second part: one '/' between, none added after one.
std::string path_join(const std::string& a, const std::string& b) {
  if (a.empty()) return b;
  return a.back() == '/' ? a + b : a + "/" + b;
}

}  // namespace

int run_eval_dataset(int argc, char** argv) {
  const io::ArgParser parser = make_parser();
  const io::ParsedArgs a = parser.parse(argc, argv);
  // One of each pair of names (ours, the official eval.py's).
  auto either = [&](const char* ours, const char* official) {
    if (a.has(ours) == a.has(official))
      throw io::UsageError(std::string("give exactly one of ") + ours + " and " + official, a.usage());
    return a.get(a.has(ours) ? ours : official);
  };
  const std::string dataset = either("--dataset", "--img-path");
  const std::string pred_root = either("--pred", "--output-root");
  DatasetEvalSettings s;
  s.size = int(count_at_least(a, "--size", 518, 14));
  s.camera = a.get("--camera");
  s.stride = count_at_least(a, "--stride", 1, 1);
  s.max_frames = count_at_least(a, "--max-frames", 0, 0);
  s.align_scale = !a.has("--no-align-scale");
  s.depth_rel_delta_threshold = positive(a, "--depth-rel-delta-threshold", 1.25);
  s.point_f1_threshold = positive(a, "--point-f1-threshold", 0.25);
  s.point_eval_max_points = count_at_least(a, "--eval-max-points", 100000, 1);
  s.point_eval_oversample_factor = count_at_least(a, "--eval-oversample-factor", 4, 1);
  if (a.has("--eval-voxel-size")) s.point_eval_voxel_size = positive(a, "--eval-voxel-size", 0);
  if (s.size == 224) throw io::UsageError("--size 224 takes the official square-crop path, which is not reproduced", a.usage());
  const bool quiet = a.has("--quiet");

  if (!fs::is_directory(pred_root)) throw std::runtime_error("--pred " + pred_root + ": not a folder");
  const std::string out_root = a.has("--output") ? a.get("--output") : pred_root;
  const fs::path summary_path = fs::path(out_root) / "summary.json", metrics_dir = fs::path(out_root) / "metrics";
  if (!a.has("--overwrite") && (fs::exists(summary_path) || fs::exists(metrics_dir)))
    throw std::runtime_error(out_root + " already holds an evaluation (summary.json or metrics/); use --overwrite "
                             "to replace it, or --output DIR");
  const auto sequences = list_dataset_sequences(dataset, a.get("--data-roots-file"));
  fs::create_directories(metrics_dir);

  std::vector<ordered_json> results;
  ordered_json failed = ordered_json::array();
  for (size_t k = 0; k < sequences.size(); ++k) {
    const auto& seq = sequences[k];
    // Paths as the official code records them: the roots joined as given (os.path.join).
    const std::string pred_dir = path_join(pred_root, seq.name);
    const std::string plot = a.has("--no-plots") ? "" : path_join(path_join(out_root, "plots"), seq.name + "_traj_3d.png");
    try {
      std::vector<std::string> notes;
      ordered_json r = evaluate_dataset_sequence(seq, pred_dir, plot, s, &notes);
      if (!quiet)
        for (const auto& line : notes) std::fprintf(stderr, "eval %s: note: %s\n", seq.name.c_str(), line.c_str());
      io::write_python_json((metrics_dir / (seq.name + ".json")).string(), r);
      if (!quiet) {
        std::fprintf(stderr, "eval %s (%zu/%zu):", seq.name.c_str(), k + 1, sequences.size());
        if (r.contains("pose")) std::fprintf(stderr, " ate_rmse %.6g", r["pose"]["ate_rmse"].get<double>());
        if (r.contains("video_dpt"))
          std::fprintf(stderr, " abs_rel %.6g delta %.6g", r["video_dpt"]["abs_rel"].get<double>(),
                       r["video_dpt"]["rel_delta"].get<double>());
        if (r.contains("pointcloud"))
          for (const auto& [branch, m] : r["pointcloud"].items())
            std::fprintf(stderr, " %s cd %.6g f1 %.4f", branch.c_str(), m["cd"].get<double>(), m["f1"].get<double>());
        if (r.contains("skipped")) std::fprintf(stderr, " skipped (no ground truth)");
        std::fprintf(stderr, "\n");
      }
      results.push_back(std::move(r));
    } catch (const std::exception& e) {
      std::fprintf(stderr, "longstream eval: %s: error: %s\n", seq.name.c_str(), e.what());
      failed.push_back({{"sequence", seq.name}, {"error", e.what()}});
    }
  }
  ordered_json summary = summarize_dataset_eval(results);
  if (!failed.empty()) summary["failed_sequences"] = failed;  // not an official key: only when needed
  io::write_python_json(summary_path.string(), summary);
  if (!quiet)
    std::fprintf(stderr, "eval: %zu of %zu sequences evaluated; wrote %s\n", results.size(), sequences.size(),
                 summary_path.string().c_str());
  return failed.empty() ? 0 : 1;
}

}  // namespace longstream::cli
