#include "cli/viewer/run_folder_scene.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "io/formats/npy_file.hpp"
#include "io/formats/ply_file.hpp"
#include "io/formats/point_selection.hpp"
#include "cli/viewer/scene_json.hpp"

namespace longstream::cli::viewer {

namespace fs = std::filesystem;

namespace {

std::optional<std::string> read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace

size_t ply_vertex_count(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read " + path);
  std::string line;
  std::getline(in, line);
  if (line != "ply") throw std::runtime_error(path + ": not a PLY file");
  for (int i = 0; i < 64 && std::getline(in, line); ++i) {
    if (line == "end_header") break;
    long long n = -1;
    if (std::sscanf(line.c_str(), "element vertex %lld", &n) == 1 && n >= 0) return size_t(n);
  }
  throw std::runtime_error(path + ": no vertex count in the PLY header");
}

RunFolderScene::RunFolderScene(const std::string& dir) : dir_(dir), run_(dir) {
  if (const auto text = read_bytes((fs::path(dir) / "summary.json").string())) {
    summary_ = nlohmann::json::parse(*text, nullptr, false);
    if (summary_.is_discarded()) throw std::runtime_error(dir + "/summary.json: not valid JSON");
    if (summary_.contains("settings") && summary_["settings"].contains("model_input")) {
      width_ = summary_["settings"]["model_input"].value("width", 0);
      height_ = summary_["settings"]["model_input"].value("height", 0);
    }
  }
  for (Branch b : {Branch::PointHead, Branch::DptUnproj}) {
    BranchFiles& f = b == Branch::PointHead ? point_head_ : dpt_unproj_;
    const std::string name = branch_name(b);
    for (const auto& frame : run_.frames()) {
      const std::string ply = frame_file(("points/" + name).c_str(), frame.index, "ply");
      if (!fs::is_regular_file(ply)) continue;
      f.frame_points[frame.index] = ply_vertex_count(ply);
      if (fs::is_regular_file(frame_file(("points/" + name + "_conf").c_str(), frame.index, "npy"))) ++f.frames_with_confidence;
    }
    const std::string merged = (fs::path(dir) / "points" / (name + "_full.ply")).string();
    if (fs::is_regular_file(merged)) {
      f.merged = true;
      f.merged_points = ply_vertex_count(merged);
    }
  }
  for (const auto& frame : run_.frames()) {
    rgb_frames_ += fs::is_regular_file(frame_file("images/rgb", frame.index, "png"));
    depth_frames_ += fs::is_regular_file(frame_file("depth/dpt_plasma", frame.index, "png"));
  }
}

std::string RunFolderScene::frame_file(const char* sub, int64_t index, const char* ext) const {
  char name[48];
  std::snprintf(name, sizeof name, "frame_%06lld.%s", static_cast<long long>(index), ext);
  return (fs::path(dir_) / sub / name).string();
}

nlohmann::json RunFolderScene::describe() const {
  nlohmann::json d;
  d["mode"] = "run";
  d["name"] = folder_name(dir_);
  d["width"] = width_;
  d["height"] = height_;
  nlohmann::json frames = nlohmann::json::array();
  for (const auto& f : run_.frames()) {
    auto j = camera_json(f.index, f.w2c, f.known ? *f.known : f.predicted);
    j["rgb"] = fs::is_regular_file(frame_file("images/rgb", f.index, "png"));
    j["depth"] = fs::is_regular_file(frame_file("depth/dpt_plasma", f.index, "png"));
    for (Branch b : {Branch::PointHead, Branch::DptUnproj}) {
      const auto it = files(b).frame_points.find(f.index);
      j["points"][branch_name(b)] = it == files(b).frame_points.end() ? 0 : it->second;
    }
    frames.push_back(j);
  }
  d["frames"] = frames;
  nlohmann::json unavailable = nlohmann::json::array();
  for (Branch b : {Branch::PointHead, Branch::DptUnproj}) {
    const BranchFiles& f = files(b);
    size_t total = 0;
    for (const auto& [index, n] : f.frame_points) total += n;
    const bool per_frame = !f.frame_points.empty();
    const bool confidence = per_frame && f.frames_with_confidence == f.frame_points.size();
    d["branches"][branch_name(b)] = {{"available", per_frame || f.merged},
                                     {"per_frame", per_frame},
                                     {"confidence", confidence},
                                     {"points", per_frame ? total : f.merged_points}};
    const std::string name = branch_name(b);
    if (!per_frame && !f.merged)
      unavailable.push_back(name + " points: none in this run (--poses-only, or no point outputs)");
    else if (!per_frame)
      unavailable.push_back(name + ": no per-frame points (the run was written with per-frame files off), so only "
                                   "the merged cloud of all frames, without confidences");
    else if (!confidence)
      unavailable.push_back(name + ": no per-point confidences stored (points/" + name +
                            "_conf/ missing: a run from an older version), so no confidence threshold");
  }
  if (rgb_frames_ == 0) unavailable.push_back("RGB previews: not written by this run (images/rgb/, per-frame files off)");
  if (depth_frames_ == 0)
    unavailable.push_back("depth previews: not written by this run (depth/dpt_plasma/, per-frame files off)");
  if (summary_.is_null()) unavailable.push_back("summary.json: missing (the run did not finish)");
  d["unavailable"] = unavailable;
  d["summary"] = summary_figures(summary_);
  return d;
}

PointSet RunFolderScene::frame_points(Branch b, int64_t index, float min_confidence) const {
  const std::string name = branch_name(b);
  const io::PlyCloud cloud = io::read_ply(frame_file(("points/" + name).c_str(), index, "ply"));
  const size_t n = cloud.size();
  std::vector<uint8_t> keep;
  if (min_confidence > 0) {
    const std::string conf_path = frame_file(("points/" + name + "_conf").c_str(), index, "npy");
    if (!fs::is_regular_file(conf_path))
      throw SceneRefusal(409, "frame " + std::to_string(index) + " has no stored " + name + " confidences");
    const io::NpyArray conf = io::read_npy(conf_path);
    if (conf.values.size() != n)
      throw std::runtime_error(conf_path + ": " + std::to_string(conf.values.size()) + " confidences for " +
                               std::to_string(n) + " points");
    const std::vector<float> c(conf.values.begin(), conf.values.end());
    keep = io::select_points(io::PointFilter{min_confidence, 0}, c, {}, n);
  }
  PointSet set;
  for (size_t i = 0; i < n; ++i) {
    if (!keep.empty() && !keep[i]) continue;
    set.xyz.insert(set.xyz.end(), &cloud.xyz[3 * i], &cloud.xyz[3 * i] + 3);
    if (cloud.rgb.empty())
      set.rgb.insert(set.rgb.end(), {200, 200, 200});
    else
      set.rgb.insert(set.rgb.end(), &cloud.rgb[3 * i], &cloud.rgb[3 * i] + 3);
  }
  set.matched = set.size();
  return set;
}

PointSet RunFolderScene::points(const PointQuery& q) const {
  const BranchFiles& f = files(q.branch);
  const std::string name = branch_name(q.branch);
  if (q.frame) {
    if (!f.frame_points.count(*q.frame)) {
      bool known = false;
      for (const auto& fr : run_.frames()) known = known || fr.index == *q.frame;
      throw SceneRefusal(404, known ? "frame " + std::to_string(*q.frame) + " has no per-frame " + name + " points"
                                    : "no frame " + std::to_string(*q.frame) + " in this run");
    }
    PointSet set = frame_points(q.branch, *q.frame, q.min_confidence);
    reduce_to_budget(set, q.budget, uint64_t(*q.frame));
    return set;
  }
  if (!f.frame_points.empty()) {
    // Each frame's share of the budget, so that no more than about one frame beyond the
    // budget is ever held.
    size_t total = 0;
    for (const auto& [index, n] : f.frame_points) total += n;
    PointSet all;
    for (const auto& [index, n] : f.frame_points) {
      PointSet set = frame_points(q.branch, index, q.min_confidence);
      all.matched += set.matched;
      if (total > q.budget) reduce_to_budget(set, size_t(std::ceil(double(q.budget) * double(n) / double(total))), uint64_t(index));
      all.xyz.insert(all.xyz.end(), set.xyz.begin(), set.xyz.end());
      all.rgb.insert(all.rgb.end(), set.rgb.begin(), set.rgb.end());
    }
    reduce_to_budget(all, q.budget, 0);
    return all;
  }
  if (!f.merged) throw SceneRefusal(404, "no " + name + " points in this run");
  if (q.min_confidence > 0)
    throw SceneRefusal(409, "the merged " + name + " cloud has no confidences (the run wrote no per-frame points)");
  const io::PlyCloud cloud = io::read_ply((fs::path(dir_) / "points" / (name + "_full.ply")).string());
  PointSet set;
  set.xyz = cloud.xyz;
  set.rgb = cloud.rgb.empty() ? std::vector<uint8_t>(cloud.xyz.size(), 200) : cloud.rgb;
  set.matched = set.size();
  reduce_to_budget(set, q.budget, 0);
  return set;
}

std::optional<std::string> RunFolderScene::image(int64_t frame, FrameImage kind) const {
  return read_bytes(frame_file(kind == FrameImage::Rgb ? "images/rgb" : "depth/dpt_plasma", frame, "png"));
}

}  // namespace longstream::cli::viewer
