#include "io/writers/sequence_writer.hpp"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <stdexcept>

#include "io/formats/atomic_file.hpp"
#include "io/formats/file_write.hpp"
#include "io/formats/npy_file.hpp"
#include "io/formats/ply_file.hpp"
#include "io/formats/python_float.hpp"
#include "io/formats/writer_state.hpp"
#include "io/writers/image_files.hpp"
#include "io/writers/trajectory_plot.hpp"
#include "engine/pose/camera.hpp"
#include "engine/pose/unproject.hpp"
#include "engine/random/numpy_generator.hpp"

namespace longstream::io {

namespace fs = std::filesystem;

namespace {

const char* const kOwnedEntries[] = {"poses", "depth", "images", "points", "summary.json"};

void make_dirs(const fs::path& p) {
  std::error_code ec;
  fs::create_directories(p, ec);
  if (ec) throw WriteFailed(p.string(), ec.message());
}

// What must be the same for a resumed run to continue a folder.
std::string options_fingerprint(const OutputOptions& o) {
  std::string s;
  for (bool b : {o.save_poses, o.save_depth, o.save_depth_previews, o.save_images, o.save_videos, o.save_frame_points,
                 o.save_merged_points, o.colmap.has_value()})
    s += b ? '1' : '0';
  s += ' ' + std::to_string(o.max_frame_points) + ' ' + std::to_string(o.max_merged_points) + ' ' +
       python_float_repr(o.point_filter.min_confidence) + ' ' + python_float_repr(o.point_filter.percentile) + ' ' +
       std::to_string(int(o.merged_selection));
  if (o.mcap) s += " mcap " + o.mcap->fingerprint();
  if (o.colmap)
    s += ' ' + o.colmap->dir + ' ' + std::to_string(o.colmap->text) + std::to_string(o.colmap->shared_camera) + ' ' +
         std::to_string(o.colmap->max_points);
  return s;
}

void check_len(size_t have, size_t want, const char* field, int64_t index) {
  if (have != want)
    throw std::invalid_argument("frame " + std::to_string(index) + ": " + field + " has " + std::to_string(have) +
                                " values, expected " + std::to_string(want));
}

}  // namespace

SequenceWriter::SequenceWriter() = default;
SequenceWriter::~SequenceWriter() = default;

void SequenceWriter::open(const std::string& out_dir, const OutputOptions& options) {
  if (open_) throw std::logic_error("SequenceWriter::open called twice");
  options_ = options;
  dir_ = out_dir;
  const fs::path root(out_dir);
  std::error_code ec;
  if (fs::exists(root, ec)) {
    if (!fs::is_directory(root, ec)) throw std::runtime_error("output path " + out_dir + " is not a folder");
    if (!fs::is_empty(root, ec)) {
      if (!options.overwrite)
        throw std::runtime_error("output folder " + out_dir + " is not empty (use --overwrite to replace it)");
      for (const char* name : kOwnedEntries) {
        fs::remove_all(root / name, ec);
        if (ec) throw std::runtime_error("cannot remove " + (root / name).string() + ": " + ec.message());
      }
    }
  }
  make_folders();
  if (options.save_poses) poses_.open((root / "poses").string());
  make_writers();
  if (options.colmap) colmap_ = std::make_unique<ColmapExport>(*options.colmap);
  if (options.mcap) mcap_ = std::make_unique<McapRecording>(*options.mcap);
  open_ = true;
}

void SequenceWriter::make_folders() const {
  const fs::path root(dir_);
  make_dirs(root);
  if (options_.save_poses) make_dirs(root / "poses");
  if (options_.save_depth) {
    make_dirs(root / "depth" / "dpt");
    make_dirs(root / "depth" / "dpt_conf");
  }
  if (options_.save_depth_previews) make_dirs(root / "depth" / "dpt_plasma");
  if (options_.save_images) make_dirs(root / "images" / "rgb");
  if (options_.save_frame_points) {
    make_dirs(root / "points" / "point_head");
    make_dirs(root / "points" / "dpt_unproj");
    make_dirs(root / "points" / "point_head_conf");
    make_dirs(root / "points" / "dpt_unproj_conf");
  }
  if (options_.save_merged_points) make_dirs(root / "points");
}

void SequenceWriter::make_writers() {
  const fs::path root(dir_);
  // The previews do not need the PNG series (live runs write the videos only); each is
  // created, with its folder, on its first frame.
  if (options_.save_videos) {
    rgb_video_ = std::make_unique<PreviewVideo>((root / "images" / "rgb.mp4").string());
    depth_video_ = std::make_unique<PreviewVideo>((root / "depth" / "dpt_plasma.mp4").string());
  }
  if (options_.save_merged_points) {
    // Seeds 0 / 1 as the official point_head / dpt_unproj merges.
    // The confidence rule is applied by select_points; 0 here drops NaN confidences only.
    point_head_ = std::make_unique<MergedPointCloud>(options_.max_merged_points, 0.0f, 0,
                                                     (root / "points" / "point_head_full.spill").string(),
                                                     options_.merged_selection);
    dpt_unproj_ = std::make_unique<MergedPointCloud>(options_.max_merged_points, 0.0f, 1,
                                                     (root / "points" / "dpt_unproj_full.spill").string(),
                                                     options_.merged_selection);
  }
}

std::string SequenceWriter::frame_path(const std::string& sub, int64_t index, const char* ext) const {
  char name[64];
  std::snprintf(name, sizeof(name), "frame_%06lld.%s", static_cast<long long>(index), ext);
  return (fs::path(dir_) / sub / name).string();
}

void SequenceWriter::write_frame_points(const std::string& sub, int64_t index, std::span<const float> xyz,
                                        std::span<const uint8_t> rgb, std::span<const float> conf,
                                        std::span<const uint8_t> keep) {
  std::vector<float> pts, confs;
  std::vector<uint8_t> cols;
  const size_t n = xyz.size() / 3;
  for (size_t i = 0; i < n; ++i) {
    if (!keep.empty() && keep[i] == 0) continue;
    pts.insert(pts.end(), &xyz[3 * i], &xyz[3 * i] + 3);
    if (!rgb.empty()) cols.insert(cols.end(), &rgb[3 * i], &rgb[3 * i] + 3);
    if (!conf.empty()) confs.push_back(conf[i]);
  }
  const size_t m = pts.size() / 3;
  if (m > options_.max_frame_points) {
    // The official reduction: default_rng(frame index).choice(m, budget, replace=False).
    const auto idx = random::NumpyGenerator(uint64_t(index)).choice_without_replacement(int64_t(m),
                                                                                       int64_t(options_.max_frame_points));
    std::vector<float> p2, f2;
    std::vector<uint8_t> c2;
    for (int64_t i : idx) {
      p2.insert(p2.end(), &pts[3 * i], &pts[3 * i] + 3);
      if (!cols.empty()) c2.insert(c2.end(), &cols[3 * i], &cols[3 * i] + 3);
      if (!confs.empty()) f2.push_back(confs[size_t(i)]);
    }
    pts.swap(p2);
    cols.swap(c2);
    confs.swap(f2);
  }
  write_ply(frame_path(sub, index, "ply"), pts, cols);
  // The PLY layout stays the official one; each point's confidence goes beside it, in the
  // PLY's order (the viewer's confidence threshold reads it).
  if (!conf.empty()) write_npy_f32(frame_path(sub + "_conf", index, "npy"), {int64_t(confs.size())}, confs);
}

void SequenceWriter::add_frame(const io::FrameResult& f) {
  if (!open_) throw std::logic_error("SequenceWriter::add_frame before open");
  if (f.index < 0) throw std::invalid_argument("frame index must be >= 0");
  if (f.height <= 0 || f.width <= 0) throw std::invalid_argument("frame " + std::to_string(f.index) + ": no size");
  const size_t n = size_t(f.height) * size_t(f.width);
  auto optional_len = [&](size_t have, size_t want, const char* field) {
    if (have != 0) check_len(have, want, field, f.index);
  };
  optional_len(f.depth.size(), n, "depth");
  optional_len(f.depth_conf.size(), n, "depth_conf");
  optional_len(f.points_cam.size(), 3 * n, "points_cam");
  optional_len(f.points_conf.size(), n, "points_conf");
  optional_len(f.rgb.size(), 3 * n, "rgb");
  optional_len(f.sky_mask.size(), n, "sky_mask");

  if (f.known_intrinsics) focal_errors_.add(f.intrinsics, *f.known_intrinsics);
  if (options_.save_poses) {
    poses_.add(f);
    const auto c = pose::camera_center(f.w2c);
    centres_.push_back({c[0], c[1], c[2]});
  }

  std::vector<float> depth_out;
  if (!f.depth.empty() && (options_.save_depth || options_.save_depth_previews || depth_video_)) {
    depth_out = f.depth;
    if (!f.sky_mask.empty())
      for (size_t p = 0; p < n; ++p)
        if (f.sky_mask[p] == 0) depth_out[p] = 0;
    if (options_.save_depth) {
      write_npy_f32(frame_path("depth/dpt", f.index, "npy"), {f.height, f.width}, depth_out);
      if (!f.depth_conf.empty())
        write_npy_f32(frame_path("depth/dpt_conf", f.index, "npy"), {f.height, f.width}, f.depth_conf);
    }
    if (options_.save_depth_previews || depth_video_) {
      const auto preview = plasma_depth_preview(depth_out, f.height, f.width);
      if (options_.save_depth_previews)
        write_rgb_png(frame_path("depth/dpt_plasma", f.index, "png"), preview, f.height, f.width);
      if (depth_video_) depth_video_->add(preview, f.height, f.width);
    }
  }
  if (!f.rgb.empty()) {
    if (options_.save_images) write_rgb_png(frame_path("images/rgb", f.index, "png"), f.rgb, f.height, f.width);
    if (rgb_video_) rgb_video_->add(f.rgb, f.height, f.width);
  }

  const bool want_points = options_.save_frame_points || options_.save_merged_points;
  if (want_points && !f.points_cam.empty()) {
    const auto world = pose::camera_points_to_world(f.points_cam, f.w2c);
    const auto keep = select_points(options_.point_filter, f.points_conf, f.sky_mask, n);
    if (options_.save_frame_points) write_frame_points("points/point_head", f.index, world, f.rgb, f.points_conf, keep);
    if (options_.save_merged_points) point_head_->add(world, f.rgb, f.points_conf, keep);
  }
  if ((want_points || colmap_) && !f.depth.empty()) {
    const auto world = pose::unproject_depth_to_world(f.depth, f.height, f.width, f.camera_intrinsics(), f.w2c);
    const auto keep = select_points(options_.point_filter, f.depth_conf, f.sky_mask, n);
    if (options_.save_frame_points) write_frame_points("points/dpt_unproj", f.index, world, f.rgb, f.depth_conf, keep);
    if (options_.save_merged_points) dpt_unproj_->add(world, f.rgb, f.depth_conf, keep);
    if (colmap_) {
      if (f.rgb.empty()) throw std::invalid_argument("frame " + std::to_string(f.index) + ": COLMAP export needs rgb");
      colmap_->add_frame({f.index, f.height, f.width, f.w2c, f.camera_intrinsics(), f.rgb, world, keep, f.depth_conf});
    }
  }
  if (mcap_) mcap_->add_frame(f);
  ++frames_;
}

void SequenceWriter::finish(const nlohmann::json& summary) {
  if (!open_) throw std::logic_error("SequenceWriter::finish before open");
  if (options_.save_poses) {
    poses_.close();
    if (!centres_.empty()) {
      TrajectoryPlot plot;
      plot.prediction = centres_;
      plot.prediction_label = "prediction";
      plot.title = "Predicted trajectory, " + std::to_string(centres_.size()) + " frames (top-down x-z)";
      write_trajectory_plot((fs::path(dir_) / "poses" / "trajectory.png").string(), plot);
    }
  }
  for (auto* video : {rgb_video_.get(), depth_video_.get()})
    if (video) video->close();
  nlohmann::json outputs = {{"frames", frames_}};
  const fs::path root(dir_);
  if (point_head_ && point_head_->size() > 0) {
    point_head_->write((root / "points" / "point_head_full").string());
    outputs["point_head_full_points"] = point_head_->size();
  }
  if (dpt_unproj_ && dpt_unproj_->size() > 0) {
    dpt_unproj_->write((root / "points" / "dpt_unproj_full").string());
    outputs["dpt_unproj_full_points"] = dpt_unproj_->size();
  }
  nlohmann::json doc = summary.is_object() ? summary : nlohmann::json::object();
  if (!summary.is_object() && !summary.is_null()) doc["summary"] = summary;
  if (!focal_errors_.empty()) doc["intrinsics"]["focal_error_vs_given"] = focal_errors_.report();
  if (colmap_) {
    nlohmann::json extra = {{"run", dir_}};
    if (doc.contains("intrinsics")) extra["intrinsics"] = doc["intrinsics"];
    if (doc.contains("point_filter")) extra["point_filter"] = doc["point_filter"];
    const auto report = colmap_->finish(extra);
    outputs["colmap"] = {{"dir", options_.colmap->dir}, {"images", report["images"]}, {"points3D", report["points3D"]},
                         {"mean_reprojection_error_px", report["mean_reprojection_error_px"]}};
  }
  if (mcap_) outputs["mcap"] = mcap_->finish();
  doc["outputs"] = outputs;
  write_file_atomically((root / "summary.json").string(), doc.dump(2) + "\n");
  open_ = false;
}

void SequenceWriter::save(std::ostream& state) {
  if (!open_) throw std::logic_error("SequenceWriter::save before open");
  StateOut out(state);
  out.tag("SEQW");
  out.str(options_fingerprint(options_));
  out.put<uint64_t>(frames_);
  out.vec(centres_);
  focal_errors_.save(state);
  if (options_.save_poses) poses_.save(state);
  for (auto* video : {rgb_video_.get(), depth_video_.get()})
    if (video) video->save(state);
  for (auto* cloud : {point_head_.get(), dpt_unproj_.get()})
    if (cloud) cloud->save(state);
  if (colmap_) colmap_->save(state);
  if (mcap_) mcap_->save(state);
}

void SequenceWriter::resume(const std::string& out_dir, const OutputOptions& options, std::istream& state) {
  if (open_) throw std::logic_error("SequenceWriter::resume on an open writer");
  if (!fs::is_directory(out_dir)) throw std::runtime_error("cannot resume: no output folder " + out_dir);
  options_ = options;
  dir_ = out_dir;
  StateIn in(state);
  in.tag("SEQW");
  if (in.str() != options_fingerprint(options))
    throw std::runtime_error("cannot resume " + out_dir + ": the checkpoint was written with other output options");
  frames_ = size_t(in.get<uint64_t>());
  centres_ = in.vec<std::array<double, 3>>();
  focal_errors_.restore(state);
  // The recording's partial file goes on from its checkpoint (it may be in the folder).
  std::vector<std::string> keep;
  if (options.mcap) keep.push_back(McapWriter::partial_path(options.mcap->file));
  remove_partial_files(out_dir, keep);
  make_folders();
  if (options.save_poses) poses_.restore((fs::path(out_dir) / "poses").string(), state);
  make_writers();
  for (auto* video : {rgb_video_.get(), depth_video_.get()})
    if (video) video->restore(state);
  for (auto* cloud : {point_head_.get(), dpt_unproj_.get()})
    if (cloud) cloud->restore(state);
  if (options.colmap) colmap_ = std::make_unique<ColmapExport>(*options.colmap, state);
  if (options.mcap) mcap_ = std::make_unique<McapRecording>(*options.mcap, state);
  open_ = true;
}

}  // namespace longstream::io
