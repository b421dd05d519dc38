#pragma once
// `longstream export OUT --glb FILE`: a run's point cloud (one branch, all frames or one)
// and optionally its cameras as frustum meshes, in one .glb (io/writers/glb_file.hpp).
//
// Where the points come from (docs/outputs.md, "GLB export"):
//  - dpt_unproj, when the run has its per-frame depth maps: unprojected again from
//    depth/dpt/ (with depth/dpt_conf/, images/rgb/, the poses and intrinsics) and chosen by
//    io::select_points, so masks, confidence filters and known intrinsics apply; all frames
//    are merged as the run merges them (NumPy's choice with seed 1 past --max-points,
//    default 2,000,000), one frame as the run's per-frame PLY (seed = the frame index, past
//    --max-points, default 200,000). The export's filters apply, not the run's: with the
//    run's options these are the points of its points/dpt_unproj_full.ply or
//    points/dpt_unproj/frame_N.ply, in the same order.
//  - otherwise (point_head, whose per-pixel points and confidences the run does not
//    keep; or a run without per-frame files): the run's PLY, points/<branch>_full.ply or
//    points/<branch>/frame_N.ply, as it is, or NumPy's choice of --max-points of its
//    points (seed 0 / 1 / the frame index, as the run's budgets); masks and confidence
//    filters are refused there, since the PLY has no confidences or pixels.
#include <cstdint>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "io/options/args.hpp"
#include "cli/export_options.hpp"
#include "io/sources/frame_masks.hpp"
#include "io/formats/point_selection.hpp"
#include "io/writers/run_folder.hpp"

namespace longstream::cli {

struct GlbExportOptions {
  std::string file;
  std::string branch = "dpt_unproj";  // or point_head (the run folder's names)
  std::optional<int64_t> frame;       // nullopt: all frames (the merged cloud)
  bool cameras = false;               // one frustum mesh per exported frame
  std::optional<double> camera_size;  // nullopt: kCameraSizeFraction of the scene extent
  std::optional<size_t> max_points;   // nullopt: the run's budgets (see above)
  bool overwrite = false;
};

// The frustum depth by default: this fraction of the scene extent, the diagonal of the
// box between the 5th and 95th percentiles of the exported points per axis (outliers
// left out); with no points, of the camera centres' bounding box; 1 if that is empty too.
constexpr double kCameraSizeFraction = 0.05;

// --glb FILE, --branch, --frame N, --all-frames, --cameras, --camera-size S, --max-points N.
void add_glb_options(io::ArgParser& parser);
// nullopt without --glb (then its other options are a io::UsageError); checks FILE before
// any work (io::check_glb_path).
std::optional<GlbExportOptions> glb_options(const io::ParsedArgs& args, bool overwrite);

struct GlbFilters {
  io::PointFilter filter;
  bool has_masks = false;  // --masks given (then `masks` is set)
  const io::FrameMasks* masks = nullptr;
  KnownCamera* known = nullptr;  // --intrinsics / --calibration
};

// Writes the file; returns {"file", "branch", "frames", "points", "cameras",
// "camera_size", "source"}. Errors are one line (std::runtime_error).
nlohmann::json export_glb(const io::RunFolder& run, const GlbExportOptions& options, const GlbFilters& filters);

}  // namespace longstream::cli
