#pragma once
// The COLMAP export of a reconstruction, frame by frame with bounded memory, in the
// layout Gaussian-splatting trainers (3DGS, gsplat, nerfstudio) read as it is:
//   DIR/images/frame_%06d.png      the model input (the intrinsics are for this size)
//   DIR/sparse/0/cameras.bin, images.bin, points3D.bin   (.txt with `text`)
//   DIR/longstream_export.json     what was exported and how (also marks DIR as ours)
// One PINHOLE camera per image (or one shared: the mean of the frames' intrinsics),
// image id = camera id = frame index + 1, poses = the world-to-camera matrices. The
// points are the depth-unprojected cloud selected as the merged dpt_unproj cloud
// (same budget rule and NumPy selection, seed 1), each with a track of one element:
// the image and pixel it came from, whose centre is point2D (u + 0.5, v + 0.5). So
// with per-frame cameras the points reproject onto their pixels (error ~1e-4 px); the
// reprojection error written is measured, not assumed.
//
// Intrinsics come in the OpenCV convention the unprojection uses (top-left pixel centre
// at (0, 0)) and are written in COLMAP's (at (0.5, 0.5)): cx + 0.5, cy + 0.5.
#include <cstdint>
#include <istream>
#include <memory>
#include <ostream>
#include <span>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "io/formats/merged_point_cloud.hpp"
#include "engine/pose/camera.hpp"

namespace longstream::io {

struct ColmapExportOptions {
  std::string dir;
  bool text = false;           // .txt instead of .bin
  bool shared_camera = false;  // one camera for every image
  size_t max_points = 2000000;
  bool overwrite = false;      // replace an earlier export in `dir` (never other content)
};

struct ColmapFrame {
  int64_t index = 0;
  int height = 0, width = 0;
  pose::CameraW2C w2c;
  pose::Intrinsics K;                 // model pixels, OpenCV convention
  std::span<const uint8_t> rgb;       // H*W*3
  std::span<const float> world;       // H*W*3 world points, one per pixel
  std::span<const uint8_t> selected;  // H*W, 1 = a point (select_points)
  std::span<const float> conf;        // H*W or empty: as the merged cloud, NaN or < 0 drops
};

class ColmapExport {
 public:
  // Prepares the folder: a non-empty one is refused unless it holds an earlier export
  // (longstream_export.json) and `overwrite` is set; then its images/ and sparse/ go.
  explicit ColmapExport(const ColmapExportOptions& options);
  // The constructor's refusals, without touching anything: for a check before any work.
  static void check_folder(const ColmapExportOptions& options);
  // Continues an export from a checkpoint save() wrote (the folder is left as it is).
  ColmapExport(const ColmapExportOptions& options, std::istream& state);
  ~ColmapExport();
  void add_frame(const ColmapFrame& frame);
  // The per-frame data and the cloud's state (a checkpoint).
  void save(std::ostream& state);
  // Writes the model and longstream_export.json (`extra` merged in); returns the report.
  nlohmann::json finish(const nlohmann::json& extra = nlohmann::json::object());

 private:
  struct FrameInfo {
    int64_t index;
    int height, width;
    pose::CameraW2C w2c;
    pose::Intrinsics K;
  };
  std::unique_ptr<MergedPointCloud> make_cloud() const;
  ColmapExportOptions options_;
  std::vector<FrameInfo> frames_;
  std::unique_ptr<MergedPointCloud> cloud_;
};

}  // namespace longstream::io
