#pragma once
// The pose text files under <out>/poses/, written one line per frame:
//   abs_pose.txt         "# w2c", then "i r00 r01 r02 r10 r11 r12 r20 r21 r22 t0 t1 t2"
//   intri.txt            "# fx fy cx cy", then "i fx fy cx cy"
//   rel_pose.txt         "# tx ty tz qx qy qz qw fov_h fov_w", then "i" + 9 values
//   trajectory_tum.txt   "timestamp tx ty tz qx qy qz qw" (camera-to-world, no header)
//   trajectory_kitti.txt 12 values of the row-major camera-to-world [R | t] (no header)
//   frames.txt           "# i source_width source_height name": the original image size
//                        and "<parent>/<file name>" (video: frame_NNNNNN) of each frame,
//                        for `longstream export` (the name is the rest of the line)
//   intri_known.txt      "# fx fy cx cy (given, model pixels)": only with known
//                        intrinsics, the ones used instead of intri.txt's prediction
// The first three are the official files (spec 10.7): float32 values printed as
// Python's repr of the double. The trajectories are for evo; they are derived in
// float64 from the float32 w2c (R^T, -R^T t, quaternion by the official algorithm).
// Each frame's line goes out in one write(2) per file (append_file.hpp), so the files
// always end on a full line; save()/restore() are the checkpoint of their lengths.
#include <array>
#include <istream>
#include <ostream>
#include <string>

#include "io/formats/append_file.hpp"
#include "io/formats/frame_result.hpp"

namespace longstream::io {

class PoseTextWriter {
 public:
  // Creates/truncates the five files in `poses_dir` (which must exist).
  void open(const std::string& poses_dir);
  void add(const io::FrameResult& frame);  // a failed write is a WriteFailed naming the file
  void close();
  bool is_open() const { return files_[0].is_open(); }

  // The byte length of each file (a checkpoint); restore() instead of open() cuts the
  // files in `poses_dir` back to those lengths and appends from there.
  void save(std::ostream& state) const;
  void restore(const std::string& poses_dir, std::istream& state);

 private:
  enum File { kAbs, kIntri, kRel, kTum, kKitti, kFrames, kKnown, kFiles };
  std::string path(File f) const;
  std::string dir_;
  std::array<AppendFile, kFiles> files_;  // intri_known.txt opens on the first known intrinsics
};

}  // namespace longstream::io
