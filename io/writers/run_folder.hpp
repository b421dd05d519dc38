#pragma once
// Reading back what `longstream run` wrote (docs/outputs.md), for `longstream export`:
// the poses files and, per frame, depth, depth confidence and the exported RGB. Errors
// are one line naming the file (and line).
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "engine/pose/camera.hpp"

namespace longstream::io {

struct RunFrame {
  int64_t index = 0;
  pose::CameraW2C w2c;                      // poses/abs_pose.txt
  pose::Intrinsics predicted;               // poses/intri.txt
  std::optional<pose::Intrinsics> known;    // poses/intri_known.txt (frames listed there)
  int source_width = 0, source_height = 0;  // poses/frames.txt (0 when absent)
  std::string source_name;                  // poses/frames.txt, else frame_%06d
  // poses/frame_times.txt (when present): the frame's number in the source, its source
  // timestamp and capture time (s since 1970).
  size_t source_index = 0;
  double timestamp = 0, capture_unix_s = 0;
};

class RunFolder {
 public:
  // Reads the pose files; the frames must agree across them.
  explicit RunFolder(std::string dir);
  const std::string& dir() const { return dir_; }
  const std::vector<RunFrame>& frames() const { return frames_; }
  bool has_frame_list() const { return has_frame_list_; }

  // depth/dpt/frame_%06d.npy as H x W float32 (sets height/width from the file).
  std::vector<float> depth(int64_t index, int& height, int& width) const;
  bool has_depth(int64_t index) const;
  bool has_rgb(int64_t index) const;
  bool has_depth_confidence(int64_t index) const;
  // depth/dpt_conf/frame_%06d.npy, which must be H x W.
  std::vector<float> depth_confidence(int64_t index, int height, int width) const;
  // images/rgb/frame_%06d.png as H x W x 3 RGB8, which must be H x W.
  std::vector<uint8_t> rgb(int64_t index, int height, int width) const;

 private:
  std::string path(const char* sub, int64_t index, const char* ext) const;
  std::string dir_;
  std::vector<RunFrame> frames_;
  bool has_frame_list_ = false;
};

}  // namespace longstream::io
