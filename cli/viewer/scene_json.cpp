#include "cli/viewer/scene_json.hpp"

#include <filesystem>

namespace longstream::cli::viewer {

nlohmann::json camera_json(int64_t index, const pose::CameraW2C& w2c, const pose::Intrinsics& K) {
  const auto c2w = pose::camera_to_world(w2c);
  nlohmann::json m = nlohmann::json::array();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) m.push_back(c2w.R[size_t(3 * r + c)]);
    m.push_back(c2w.position[size_t(r)]);
  }
  for (double v : {0.0, 0.0, 0.0, 1.0}) m.push_back(v);
  return {{"index", index}, {"c2w", m}, {"fx", K.fx}, {"fy", K.fy}, {"cx", K.cx}, {"cy", K.cy}};
}

nlohmann::json summary_figures(const nlohmann::json& s) {
  nlohmann::json f = nlohmann::json::object();
  if (!s.is_object()) return f;
  for (const char* key : {"device", "model", "input", "frames", "frames_dropped", "stop_reason", "interrupted", "live"})
    if (s.contains(key)) f[key] = s[key];
  if (s.contains("settings") && s["settings"].is_object()) {
    const auto& st = s["settings"];
    for (const char* key : {"mode", "attention", "keyframe_stride", "refresh"})
      if (st.contains(key)) f[key] = st[key];
  }
  if (s.contains("timings") && s["timings"].is_object()) {
    if (s["timings"].contains("fps")) f["fps"] = s["timings"]["fps"];
    if (s["timings"].contains("wall_s")) f["wall_s"] = s["timings"]["wall_s"];
  }
  if (s.contains("latency_ms") && s["latency_ms"].is_object())
    for (const char* key : {"p50_ms", "p95_ms", "max_ms"})
      if (s["latency_ms"].contains(key)) f[std::string("latency_") + key] = s["latency_ms"][key];
  if (s.contains("outputs") && s["outputs"].is_object())
    for (const char* key : {"point_head_full_points", "dpt_unproj_full_points"})
      if (s["outputs"].contains(key)) f[key] = s["outputs"][key];
  return f;
}

std::string folder_name(const std::string& dir) {
  std::filesystem::path p = std::filesystem::path(dir).lexically_normal();
  if (p.filename().empty()) p = p.parent_path();
  return p.filename().string();
}

}  // namespace longstream::cli::viewer
