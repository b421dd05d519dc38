#include "cli/mcap_export.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>

namespace longstream::cli {

namespace fs = std::filesystem;

namespace {

nlohmann::json run_summary(const io::RunFolder& run) {
  const fs::path p = fs::path(run.dir()) / "summary.json";
  std::ifstream in(p);
  if (!in) return nlohmann::json::object();
  try {
    return nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception&) {
    throw std::runtime_error(p.string() + ": not JSON");
  }
}

}  // namespace

bool run_folder_is_live(const io::RunFolder& run) {
  const auto s = run_summary(run);
  return s.contains("live") && s["live"].is_boolean() && s["live"].get<bool>();
}

nlohmann::json export_mcap(const io::RunFolder& run, const io::McapRecordingOptions& options,
                           std::optional<KnownCamera>& known, const std::optional<io::FrameMasks>& masks) {
  int height = 0, width = 0;  // the model input: from the first depth map, else the summary
  if (!run.has_depth(run.frames()[0].index)) {
    const auto s = run_summary(run);
    if (s.contains("settings") && s["settings"].contains("model_input")) {
      height = s["settings"]["model_input"].value("height", 0);
      width = s["settings"]["model_input"].value("width", 0);
    }
    if (height <= 0 || width <= 0)
      throw std::runtime_error(run.dir() + ": no depth/dpt/ and no model input size in summary.json");
  }
  io::McapRecording recording(options);
  for (const auto& rf : run.frames()) {
    io::FrameResult f;
    f.index = rf.index;
    f.source_name = rf.source_name;
    // A video frame has no file stem (docs/outputs.md, poses/frames.txt: videos list
    // frame_NNNNNN, images <parent>/<file>); without that list, frames count as images.
    const bool video = run.has_frame_list() && rf.source_name.find('/') == std::string::npos;
    f.stem = video ? "" : fs::path(rf.source_name).stem().string();
    f.source_index = rf.source_index;
    f.timestamp = rf.timestamp;
    f.capture_unix_s = rf.capture_unix_s;
    f.w2c = rf.w2c;
    f.intrinsics = rf.predicted;
    f.known_intrinsics = rf.known;
    if (run.has_depth(rf.index)) f.depth = run.depth(rf.index, height, width);
    f.height = height;
    f.width = width;
    if (known) f.known_intrinsics = known->model_intrinsics(rf.source_width, rf.source_height, width, height);
    const size_t n = size_t(height) * size_t(width);
    if (!f.depth.empty()) {
      // The run wrote masked pixels as depth 0 (and depth is positive elsewhere).
      f.sky_mask.resize(n);
      for (size_t p = 0; p < n; ++p) f.sky_mask[p] = std::isfinite(f.depth[p]) && f.depth[p] > 0;
      if (masks) {
        const auto m = masks->load(rf.source_name, rf.source_width, rf.source_height, width, height);
        for (size_t p = 0; p < n; ++p) f.sky_mask[p] = f.sky_mask[p] && m[p];
      }
      if (run.has_depth_confidence(rf.index)) f.depth_conf = run.depth_confidence(rf.index, height, width);
    }
    if (run.has_rgb(rf.index)) f.rgb = run.rgb(rf.index, height, width);
    recording.add_frame(f);
  }
  return recording.finish();
}

}  // namespace longstream::cli
