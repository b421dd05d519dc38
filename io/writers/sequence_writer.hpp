#pragma once
// Writes one sequence's outputs in the official layout (spec section 10.7), frame by
// frame, so a long stream never holds more than one frame (plus the bounded merged
// clouds) in memory:
//
//   SequenceWriter w;
//   w.open("out/seq", OutputOptions{});       // refuses a non-empty folder unless overwrite
//   for (...) w.add_frame(frame_result);       // pose lines, depth .npy/.png, rgb .png, points
//   w.finish(summary_json);                    // merged clouds, summary.json
//
// Every whole file is written under a .partial name and renamed when complete, and every
// appended line goes out in one write(2) (docs/outputs.md, "No torn files"); a failed write
// is a WriteFailed (io/formats/file_write.hpp). save() / resume() continue a folder after a
// kill (docs/outputs.md, "Resuming a run").
//
// Layout under the output folder:
//   poses/{abs_pose,intri,rel_pose,trajectory_tum,trajectory_kitti}.txt
//   depth/dpt/frame_%06d.npy          float32 H x W (masked pixels zeroed when a mask is given)
//   depth/dpt_conf/frame_%06d.npy     float32 H x W depth confidence (for longstream export)
//   depth/dpt_plasma/frame_%06d.png   preview
//   images/rgb/frame_%06d.png         the exported model input
//   points/point_head/frame_%06d.ply, points/dpt_unproj/frame_%06d.ply   (optional)
//   points/point_head_conf/frame_%06d.npy, points/dpt_unproj_conf/...  float32 N: the
//                                     confidence of each point of the PLY, in its order
//   points/point_head_full.{ply,npy}, points/dpt_unproj_full.{ply,npy}
//   summary.json
//   images/rgb.mp4, depth/dpt_plasma.mp4   H.264 previews, 30 fps
//   poses/trajectory.png              top-down plot of the predicted camera centres
//   poses/frames.txt, poses/intri_known.txt   see pose_text_files.hpp
//   and with OutputOptions::colmap, a COLMAP model in its own folder (colmap_export.hpp),
//   with OutputOptions::mcap, an MCAP recording (mcap_recording.hpp)
// Points are chosen by select_points (mask, then OutputOptions::point_filter) for every
// point output alike.
// Frame files are numbered by FrameResult::index.
#include <array>
#include <cstdint>
#include <istream>
#include <memory>
#include <optional>
#include <ostream>
#include <string>

#include <nlohmann/json.hpp>

#include "io/writers/colmap_export.hpp"
#include "io/writers/mcap_recording.hpp"
#include "io/formats/focal_error.hpp"
#include "io/formats/merged_point_cloud.hpp"
#include "io/formats/point_selection.hpp"
#include "io/formats/pose_text_files.hpp"
#include "io/writers/preview_video.hpp"
#include "io/formats/frame_result.hpp"

namespace longstream::io {

struct OutputOptions {
  bool overwrite = false;           // replace our subfolders in a non-empty folder
  bool save_poses = true;
  bool save_depth = true;           // depth/dpt/*.npy
  bool save_depth_previews = true;  // depth/dpt_plasma/*.png
  bool save_images = true;          // images/rgb/*.png
  bool save_videos = true;          // images/rgb.mp4, depth/dpt_plasma.mp4 (official default),
                                    // whether or not the PNG series are written
  bool save_frame_points = true;    // per-frame PLY files (official default)
  bool save_merged_points = true;   // *_full.{ply,npy}
  size_t max_frame_points = 200000;   // per-frame PLY budget (official)
  size_t max_merged_points = 2000000; // merged cloud budget (official)
  PointFilter point_filter;         // every point output: confidence threshold / percentile
  std::optional<ColmapExportOptions> colmap;  // also write a COLMAP model there
  std::optional<McapRecordingOptions> mcap;    // also record the frames as ROS 2 messages (MCAP)
  // Official: the official subset (a spill file on disk past the budget); Reservoir: a
  // uniform sample in memory, no spill file (live streams, which may run for hours).
  MergedSelection merged_selection = MergedSelection::Official;
};

class SequenceWriter {
 public:
  SequenceWriter();
  ~SequenceWriter();
  SequenceWriter(const SequenceWriter&) = delete;
  SequenceWriter& operator=(const SequenceWriter&) = delete;

  // Creates the folder. A non-empty folder is refused (std::runtime_error) unless
  // options.overwrite, which removes poses/, depth/, images/, points/ and summary.json
  // there first and leaves anything else alone.
  void open(const std::string& out_dir, const OutputOptions& options);

  // Validates the frame's array sizes against height x width, then writes it.
  void add_frame(const io::FrameResult& frame);

  // Writes the merged clouds and summary.json: `summary` (device, model, settings,
  // timings, ...) plus an "outputs" object with the frame and point counts.
  void finish(const nlohmann::json& summary);

  // A checkpoint: what the writer holds in memory (frame count, camera centres, focal
  // errors, the merged clouds' and the COLMAP export's state) and the byte length of every
  // appended file. Closes the videos' current segment (preview_video.hpp).
  void save(std::ostream& state);
  // Instead of open(): continues the folder a killed run left, from a state save() wrote
  // with the same options. Appended files are cut back to their recorded lengths and the
  // kill's .partial files are removed; the frames after the checkpoint are then given
  // again (their per-frame files are written again).
  void resume(const std::string& out_dir, const OutputOptions& options, std::istream& state);

  const std::string& out_dir() const { return dir_; }
  size_t frames_written() const { return frames_; }

 private:
  void make_folders() const;
  void make_writers();
  std::string frame_path(const std::string& sub, int64_t index, const char* ext) const;
  void write_frame_points(const std::string& sub, int64_t index, std::span<const float> xyz,
                          std::span<const uint8_t> rgb, std::span<const float> conf, std::span<const uint8_t> keep);
  FocalErrorStats focal_errors_;
  std::unique_ptr<ColmapExport> colmap_;
  std::unique_ptr<McapRecording> mcap_;

  std::vector<std::array<double, 3>> centres_;  // camera centres, for poses/trajectory.png
  std::unique_ptr<PreviewVideo> rgb_video_, depth_video_;
  std::string dir_;
  OutputOptions options_;
  bool open_ = false;
  size_t frames_ = 0;
  PoseTextWriter poses_;
  std::unique_ptr<MergedPointCloud> point_head_, dpt_unproj_;
};

}  // namespace longstream::io
