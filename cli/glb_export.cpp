#include "cli/glb_export.hpp"

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "io/writers/glb_file.hpp"
#include "io/formats/merged_point_cloud.hpp"
#include "io/formats/ply_file.hpp"
#include "engine/pose/unproject.hpp"
#include "engine/random/numpy_generator.hpp"

namespace longstream::cli {

namespace fs = std::filesystem;

namespace {

// The run's budgets (sequence_writer.hpp), the defaults of --max-points.
constexpr size_t kMergedBudget = 2000000, kFrameBudget = 200000;

std::string frame_file(const io::RunFolder& run, const std::string& sub, int64_t index, const char* ext) {
  char name[48];
  std::snprintf(name, sizeof name, "frame_%06lld.%s", static_cast<long long>(index), ext);
  return (fs::path(run.dir()) / sub / name).string();
}

// The model input size (H, W) from summary.json's settings.model_input, if it has one.
std::optional<std::pair<int, int>> summary_model_size(const io::RunFolder& run) {
  const fs::path summary = fs::path(run.dir()) / "summary.json";
  if (!fs::exists(summary)) return std::nullopt;
  try {
    std::ifstream in(summary);
    const auto j = nlohmann::json::parse(in);
    const auto& mi = j.at("settings").at("model_input");
    const int h = mi.at("height").get<int>(), w = mi.at("width").get<int>();
    if (h > 0 && w > 0) return std::make_pair(h, w);
  } catch (const std::exception&) {
    // An interrupted or foreign summary: the depth maps say it too.
  }
  return std::nullopt;
}

// The frame's model input size: the summary's, else its depth map's.
std::pair<int, int> model_size(const io::RunFolder& run, const std::optional<std::pair<int, int>>& from_summary,
                               int64_t index) {
  if (from_summary) return *from_summary;
  if (fs::exists(frame_file(run, "depth/dpt", index, "npy"))) {
    int h = 0, w = 0;
    run.depth(index, h, w);
    return {h, w};
  }
  throw std::runtime_error(run.dir() + ": cannot tell the model input size (no summary.json settings.model_input, no "
                                       "depth/dpt/), which the camera frustums need");
}

pose::Intrinsics frame_intrinsics(const io::RunFrame& f, KnownCamera* known, int height, int width) {
  if (known) return known->model_intrinsics(f.source_width, f.source_height, width, height);
  return f.known ? *f.known : f.predicted;
}

struct Cloud {
  std::vector<float> xyz;
  std::vector<uint8_t> rgb;
  size_t size() const { return xyz.size() / 3; }
};

Cloud pick(const Cloud& c, const std::vector<int64_t>& idx) {
  Cloud out;
  out.xyz.reserve(idx.size() * 3);
  out.rgb.reserve(idx.size() * 3);
  for (int64_t i : idx) {
    out.xyz.insert(out.xyz.end(), &c.xyz[3 * size_t(i)], &c.xyz[3 * size_t(i)] + 3);
    out.rgb.insert(out.rgb.end(), &c.rgb[3 * size_t(i)], &c.rgb[3 * size_t(i)] + 3);
  }
  return out;
}

// NumPy's default_rng(seed).choice(n, budget, replace=False) of the points, as the run's budgets.
Cloud budgeted(Cloud c, size_t budget, uint64_t seed) {
  if (c.size() <= budget) return c;
  return pick(c, random::NumpyGenerator(seed).choice_without_replacement(int64_t(c.size()), int64_t(budget)));
}

// Points with a non-finite coordinate leave (glTF needs finite bounds); returns how many.
size_t drop_non_finite(Cloud& c) {
  std::vector<int64_t> idx;
  for (size_t i = 0; i < c.size(); ++i)
    if (std::isfinite(c.xyz[3 * i]) && std::isfinite(c.xyz[3 * i + 1]) && std::isfinite(c.xyz[3 * i + 2]))
      idx.push_back(int64_t(i));
  const size_t dropped = c.size() - idx.size();
  if (dropped) c = pick(c, idx);
  return dropped;
}

uint64_t merged_seed(const std::string& branch) { return branch == "point_head" ? 0 : 1; }  // as the run's merges

// One frame's dpt_unproj points again from its depth map, chosen by select_points.
struct FramePoints {
  std::vector<float> world, conf;
  std::vector<uint8_t> rgb, selected;
};
FramePoints unproject_frame(const io::RunFolder& run, const io::RunFrame& f, const GlbFilters& filters) {
  int h = 0, w = 0;
  const auto depth = run.depth(f.index, h, w);
  const size_t n = size_t(h) * size_t(w);
  const auto K = frame_intrinsics(f, filters.known, h, w);
  // Masked pixels have depth 0 in the run's depth maps (depth is positive elsewhere).
  std::vector<uint8_t> keep(n);
  for (size_t p = 0; p < n; ++p) keep[p] = std::isfinite(depth[p]) && depth[p] > 0;
  if (filters.has_masks) {
    const auto m = filters.masks->load(f.source_name, f.source_width, f.source_height, w, h);
    for (size_t p = 0; p < n; ++p) keep[p] = keep[p] && m[p];
  }
  FramePoints out;
  if (filters.filter.uses_confidence() || run.has_depth_confidence(f.index)) out.conf = run.depth_confidence(f.index, h, w);
  out.selected = io::select_points(filters.filter, out.conf, keep, n);
  out.world = pose::unproject_depth_to_world(depth, h, w, K, f.w2c);
  out.rgb = run.rgb(f.index, h, w);
  return out;
}

Cloud from_depth_all_frames(const io::RunFolder& run, const std::vector<io::RunFrame>& frames, const GlbExportOptions& o,
                            const GlbFilters& filters) {
  const fs::path file(o.file);
  const std::string spill =
      (file.parent_path() / ("." + file.filename().string() + ".spill" + std::to_string(getpid()))).string();
  // The run's merge (seed 1, confidences as the run passes them), so unfiltered with the
  // default budget this is points/dpt_unproj_full.ply.
  io::MergedPointCloud cloud(o.max_points.value_or(kMergedBudget), 0.0f, merged_seed(o.branch), spill);
  for (const auto& f : frames) {
    const auto p = unproject_frame(run, f, filters);
    cloud.add(p.world, p.rgb, p.conf, p.selected, uint32_t(f.index));
  }
  cloud.select();
  return {cloud.xyz(), cloud.rgb()};
}

Cloud from_depth_one_frame(const io::RunFolder& run, const io::RunFrame& f, const GlbFilters& filters) {
  const auto p = unproject_frame(run, f, filters);
  Cloud c;
  for (size_t i = 0; i < p.selected.size(); ++i) {
    if (!p.selected[i]) continue;
    c.xyz.insert(c.xyz.end(), &p.world[3 * i], &p.world[3 * i] + 3);
    c.rgb.insert(c.rgb.end(), &p.rgb[3 * i], &p.rgb[3 * i] + 3);
  }
  return c;  // budgeted by the caller, as the run's per-frame PLY (seed = frame index)
}

Cloud from_ply(const std::string& path, const char* what_missing) {
  if (!fs::exists(path)) throw std::runtime_error(path + ": missing (" + what_missing + ")");
  io::PlyCloud ply = io::read_ply(path);
  if (ply.size() > 0 && ply.rgb.empty()) throw std::runtime_error(path + ": has no colours");
  return {std::move(ply.xyz), std::move(ply.rgb)};
}

// The 5th..95th percentile box's diagonal of the points, else the camera centres' box.
double scene_extent(const Cloud& c, const std::vector<io::RunFrame>& frames) {
  if (c.size() > 0) {
    double d2 = 0;
    for (int axis = 0; axis < 3; ++axis) {
      std::vector<float> v(c.size());
      for (size_t i = 0; i < c.size(); ++i) v[i] = c.xyz[3 * i + size_t(axis)];
      const double lo = io::linear_percentile(v, 5), hi = io::linear_percentile(std::move(v), 95);
      d2 += (hi - lo) * (hi - lo);
    }
    if (d2 > 0) return std::sqrt(d2);
  }
  pose::Vec3d lo{INFINITY, INFINITY, INFINITY}, hi{-INFINITY, -INFINITY, -INFINITY};
  for (const auto& f : frames) {
    const auto p = pose::camera_center(f.w2c);
    for (int a = 0; a < 3; ++a) lo[size_t(a)] = std::min(lo[size_t(a)], p[size_t(a)]), hi[size_t(a)] = std::max(hi[size_t(a)], p[size_t(a)]);
  }
  double d2 = 0;
  for (int a = 0; a < 3; ++a) d2 += (hi[size_t(a)] - lo[size_t(a)]) * (hi[size_t(a)] - lo[size_t(a)]);
  return d2 > 0 && std::isfinite(d2) ? std::sqrt(d2) : 1.0;
}

// Frames from blue (first) to red (last).
std::array<uint8_t, 3> camera_colour(size_t i, size_t n) {
  const double t = n > 1 ? double(i) / double(n - 1) : 0.0;
  return {uint8_t(std::lround(40 + 215 * t)), 60, uint8_t(std::lround(255 - 215 * t))};
}

}  // namespace

void add_glb_options(io::ArgParser& parser) {
  parser.option("--glb", "FILE", "write a .glb: coloured points (and with --cameras, camera frustums)")
      .option("--branch", "B", "GLB: the points of point_head or dpt_unproj", false, "dpt_unproj")
      .option("--frame", "N", "GLB: frame N's points (and camera) only")
      .flag("--all-frames", "GLB: the merged cloud of every frame (the default)")
      .flag("--cameras", "GLB: a frustum mesh per frame (pyramid to the image rectangle at depth S)")
      .option("--camera-size", "S", "GLB: frustum depth in world units", false, "0.05 x the scene extent")
      .option("--max-points", "N", "GLB: at most N points", false, "the run's budgets: 2000000, one frame 200000");
}

std::optional<GlbExportOptions> glb_options(const io::ParsedArgs& args, bool overwrite) {
  if (!args.has("--glb")) {
    for (const char* o : {"--branch", "--frame", "--all-frames", "--cameras", "--camera-size", "--max-points"})
      if (args.has(o)) throw io::UsageError(std::string(o) + " needs --glb FILE", args.usage());
    return std::nullopt;
  }
  GlbExportOptions o;
  o.file = args.get("--glb");
  if (o.file.empty()) throw io::UsageError("--glb needs a file name", args.usage());
  o.branch = args.get("--branch", "dpt_unproj");
  if (o.branch != "dpt_unproj" && o.branch != "point_head")
    throw io::UsageError("--branch must be point_head or dpt_unproj", args.usage());
  if (args.has("--frame") && args.has("--all-frames")) throw io::UsageError("give --frame N or --all-frames, not both", args.usage());
  if (args.has("--frame")) {
    const long long n = args.get_int("--frame", -1);
    if (n < 0) throw io::UsageError("--frame must be a frame index >= 0", args.usage());
    o.frame = n;
  }
  o.cameras = args.has("--cameras");
  if (args.has("--camera-size")) {
    if (!o.cameras) throw io::UsageError("--camera-size needs --cameras", args.usage());
    const double s = args.get_double("--camera-size", 0);
    if (!(s > 0) || !std::isfinite(s)) throw io::UsageError("--camera-size must be a number > 0", args.usage());
    o.camera_size = s;
  }
  if (args.has("--max-points")) {
    const long long n = args.get_int("--max-points", 0);
    if (n < 1) throw io::UsageError("--max-points must be >= 1", args.usage());
    o.max_points = size_t(n);
  }
  o.overwrite = overwrite;
  io::check_glb_path(o.file, overwrite);  // refuse before any work
  return o;
}

nlohmann::json export_glb(const io::RunFolder& run, const GlbExportOptions& o, const GlbFilters& filters) {
  std::vector<io::RunFrame> frames;
  if (o.frame) {
    for (const auto& f : run.frames())
      if (f.index == *o.frame) frames.push_back(f);
    if (frames.empty())
      throw std::runtime_error("--frame " + std::to_string(*o.frame) + ": " + run.dir() + " has no such frame (frames " +
                               std::to_string(run.frames().front().index) + ".." +
                               std::to_string(run.frames().back().index) + ")");
  } else {
    frames = run.frames();
  }
  bool from_depth = o.branch == "dpt_unproj";
  for (const auto& f : frames) from_depth = from_depth && fs::exists(frame_file(run, "depth/dpt", f.index, "npy"));

  Cloud cloud;
  std::string source;
  if (from_depth) {
    source = "depth maps (depth/dpt/)";
    if (o.frame) {
      cloud = from_depth_one_frame(run, frames[0], filters);
      drop_non_finite(cloud);
      cloud = budgeted(std::move(cloud), o.max_points.value_or(kFrameBudget), uint64_t(*o.frame));
    } else {
      cloud = from_depth_all_frames(run, frames, o, filters);  // the merge drops non-finite points itself
    }
  } else {
    if (filters.filter.uses_confidence() || filters.has_masks)
      throw std::runtime_error(
          "--min-confidence, --confidence-percentile and --masks need the depth maps, but " +
          std::string(o.branch == "point_head" ? "the run keeps the point-head points only as PLY files, without "
                                                 "confidences; use --branch dpt_unproj, or filter at run time"
                                               : run.dir() + " has no depth/dpt/ (written with --frame-files no?)"));
    const std::string sub = "points/" + o.branch;
    if (o.frame) {
      source = sub + "/" + fs::path(frame_file(run, sub, *o.frame, "ply")).filename().string();
      cloud = from_ply(frame_file(run, sub, *o.frame, "ply"),
                       "the run was written without per-frame files: --frame-files no or --no-frame-points; "
                       "export all frames instead");
    } else {
      source = sub + "_full.ply";
      cloud = from_ply((fs::path(run.dir()) / (sub + "_full.ply")).string(), "was the run --poses-only?");
    }
    drop_non_finite(cloud);
    if (o.max_points) cloud = budgeted(std::move(cloud), *o.max_points, o.frame ? uint64_t(*o.frame) : merged_seed(o.branch));
  }
  if (cloud.size() == 0) throw std::runtime_error("no " + o.branch + " points to export (all filtered out?)");

  io::GlbContent content;
  content.xyz = cloud.xyz;
  content.rgb = cloud.rgb;
  double size = 0;
  if (o.cameras) {
    size = o.camera_size.value_or(kCameraSizeFraction * scene_extent(cloud, frames));
    const auto from_summary = summary_model_size(run);
    for (size_t i = 0; i < frames.size(); ++i) {
      const auto& f = frames[i];
      const auto [h, w] = model_size(run, from_summary, f.index);
      char name[32];
      std::snprintf(name, sizeof name, "camera_%06lld", static_cast<long long>(f.index));
      content.cameras.push_back(
          {name, io::camera_frustum_mesh(f.w2c, frame_intrinsics(f, filters.known, h, w), w, h, size), camera_colour(i, frames.size())});
    }
  }
  nlohmann::json report = {{"file", o.file},
                           {"branch", o.branch},
                           {"frames", o.frame ? nlohmann::json(*o.frame) : nlohmann::json("all")},
                           {"points", cloud.size()},
                           {"cameras", content.cameras.size()},
                           {"camera_size", o.cameras ? nlohmann::json(size) : nlohmann::json(nullptr)},
                           {"source", source}};
  content.extras = {{"longstream", report}};
  content.extras["longstream"].erase("file");
  content.extras["longstream"]["run"] = run.dir();
  content.extras["longstream"]["axes"] =
      "vertices in the run's world frame (the first camera's, OpenCV axes: x right, y down, z forward); node 'world' "
      "turns them half a turn about x into glTF's y-up";
  io::write_glb(o.file, content, o.overwrite);
  return report;
}

}  // namespace longstream::cli
