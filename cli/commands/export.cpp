// longstream export: turns the outputs of `longstream run` into a COLMAP sparse model
// (cameras, poses, depth-unprojected points with their tracks, images at model size)
// and/or a .glb (coloured points, camera frustums; cli/glb_export.hpp), optionally with
// known intrinsics, masks and confidence filters applied.
#include <cmath>
#include <filesystem>
#include <iostream>

#include "io/options/args.hpp"
#include "cli/command_registry.hpp"
#include "cli/export_options.hpp"
#include "io/sources/frame_masks.hpp"
#include "cli/glb_export.hpp"
#include "cli/mcap_export.hpp"
#include "io/writers/colmap_export.hpp"
#include "io/formats/focal_error.hpp"
#include "io/writers/run_folder.hpp"
#include "engine/pose/unproject.hpp"

namespace longstream::cli {
namespace {


void write_colmap(const io::RunFolder& run, const io::ColmapExportOptions& colmap, const io::PointFilter& filter,
                  std::optional<KnownCamera>& known, const std::optional<io::FrameMasks>& masks, const std::string& masks_dir,
                  bool quiet) {
  io::ColmapExport exporter(colmap);
  io::FocalErrorStats focal_errors;
  int height = 0, width = 0;
  for (const auto& f : run.frames()) {
    const auto depth = run.depth(f.index, height, width);
    const size_t n = size_t(height) * size_t(width);
    pose::Intrinsics K = f.known ? *f.known : f.predicted;
    if (known) K = known->model_intrinsics(f.source_width, f.source_height, width, height);
    if (known || f.known) focal_errors.add(f.predicted, K);
    // Masked pixels have depth 0 in the run's depth maps (and depth is positive elsewhere).
    std::vector<uint8_t> keep(n);
    for (size_t p = 0; p < n; ++p) keep[p] = std::isfinite(depth[p]) && depth[p] > 0;
    if (masks) {
      const auto m = masks->load(f.source_name, f.source_width, f.source_height, width, height);
      for (size_t p = 0; p < n; ++p) keep[p] = keep[p] && m[p];
    }
    // Read whenever present: the merged cloud drops NaN confidences even unfiltered.
    std::vector<float> conf;
    if (filter.uses_confidence() || run.has_depth_confidence(f.index)) conf = run.depth_confidence(f.index, height, width);
    const auto selected = io::select_points(filter, conf, keep, n);
    const auto world = pose::unproject_depth_to_world(depth, height, width, K, f.w2c);
    const auto rgb = run.rgb(f.index, height, width);
    exporter.add_frame({f.index, height, width, f.w2c, K, rgb, world, selected, conf});
  }
  nlohmann::json extra = {{"run", run.dir()}};
  extra["intrinsics"]["used"] = known ? "given" : run.frames()[0].known ? "given (the run's intri_known.txt)" : "predicted";
  if (known) extra["intrinsics"]["given"] = known->describe();
  if (!focal_errors.empty()) extra["intrinsics"]["focal_error_vs_given"] = focal_errors.report();
  extra["point_filter"] = point_filter_json(filter, masks_dir);
  const auto report = exporter.finish(extra);
  if (!quiet)
    std::cerr << "wrote " << report["images"].get<size_t>() << " images and " << report["points3D"].get<size_t>()
              << " points to " << colmap.dir << "\n";
}

int run_export(int argc, char** argv) {
  io::ArgParser parser("longstream export",
                   "Export the outputs of `longstream run` (OUT) as a COLMAP model for Gaussian-splatting trainers\n"
                   "(--colmap DIR: DIR/images/ at model resolution and DIR/sparse/0/{cameras,images,points3D}.bin)\n"
                   "and/or as a binary glTF (--glb FILE: coloured points, camera frustums with --cameras)\n"
                   "and/or as a ROS 2 recording (--mcap FILE: poses, images, depth, points; docs/robotics.md).");
  parser.positional("OUT", "output folder of longstream run")
      .option("--colmap", "DIR", "where to write the COLMAP model");
  add_colmap_options(parser, false);
  add_glb_options(parser);
  add_mcap_options(parser);
  add_point_filter_options(parser);
  add_known_camera_options(parser);
  parser.flag("--overwrite", "replace an earlier export in DIR, an existing FILE").flag("--quiet", "no summary line");
  io::ParsedArgs args = parser.parse(argc, argv);
  if (args.positional().size() != 1) throw io::UsageError("give one run output folder", parser.usage());
  const bool quiet = args.has("--quiet");
  const std::string out_dir = args.positional()[0];
  const io::PointFilter filter = point_filter(args);
  auto colmap = colmap_options(args, args.has("--overwrite"), out_dir);
  auto glb = glb_options(args, args.has("--overwrite"));
  // The stamps' source is the run's (summary.json): read once the folder is known to be a run's.
  auto mcap = mcap_options(args, args.has("--overwrite"), false, io::RosStamps::Source, filter);
  if (!colmap && !glb && !mcap) throw io::UsageError("give --colmap DIR, --glb FILE and/or --mcap FILE", parser.usage());
  auto known = KnownCamera::from_args(args, quiet);
  std::optional<io::FrameMasks> masks;
  if (args.has("--masks")) masks.emplace(args.get("--masks"));

  const io::RunFolder run(out_dir);
  if ((known || masks) && !run.has_frame_list())
    throw std::runtime_error(out_dir + " has no poses/frames.txt (original image sizes and names), which --intrinsics, "
                             "--calibration and --masks need; rerun it, or give them to run");
  if (mcap) {
    if (run_folder_is_live(run)) mcap->ros.stamps = io::RosStamps::Capture;
    const auto report = export_mcap(run, *mcap, known, masks);
    if (!quiet)
      std::cerr << "wrote " << report["messages"].get<uint64_t>() << " messages of " << run.frames().size()
                << " frames to " << mcap->file << "\n";
  }
  if (colmap) write_colmap(run, *colmap, filter, known, masks, args.get("--masks"), quiet);
  if (glb) {
    GlbFilters filters{filter, masks.has_value(), masks ? &*masks : nullptr, known ? &*known : nullptr};
    const auto report = export_glb(run, *glb, filters);
    if (!quiet)
      std::cerr << "wrote " << report["points"].get<size_t>() << " points and " << report["cameras"].get<size_t>()
                << " cameras to " << glb->file << "\n";
  }
  return 0;
}

CommandRegistration registration("export", "export a run's outputs as a COLMAP model (Gaussian splatting) or a .glb", run_export);

}  // namespace
}  // namespace longstream::cli
