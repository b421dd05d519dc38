#pragma once
// Reading trajectories for evaluation. Formats:
//   w2c   : the official poses/abs_pose.txt: "i r00 r01 r02 r10 r11 r12 r20 r21 r22 t0 t1 t2"
//           (world-to-camera); a line of 12 values (no index) takes its row number.
//   kitti : 12 values per line, row-major [R | t] camera-to-world; index = row number.
//   tum   : "timestamp tx ty tz qx qy qz qw" camera-to-world; index = row number.
// Blank lines and lines starting with '#' are skipped. Any other malformed line is an
// error naming the file and line.
#include <cstdint>
#include <string>
#include <vector>

#include "engine/eval/trajectory_metrics.hpp"

namespace longstream::eval {

enum class TrajectoryFormat { W2C, Kitti, Tum };

// "w2c" | "kitti" | "tum"; throws std::invalid_argument otherwise.
TrajectoryFormat parse_trajectory_format(const std::string& name);

// The format told from the number of values on the first data line: 8 tum, 12 kitti,
// 13 w2c. Throws std::runtime_error naming the file for any other count or no data line.
TrajectoryFormat detect_trajectory_format(const std::string& path);

struct TrajectoryEntry {
  int64_t index = 0;     // frame index used for matching
  double timestamp = 0;  // TUM timestamp, else the index
  PoseC2W c2w;           // float64; for w2c input: R^T and -R^T t
  // w2c input only: the file's world->camera [R | t] as written (R row-major).
  Mat3d w2c_R{1, 0, 0, 0, 1, 0, 0, 0, 1};
  Vec3d w2c_t{0, 0, 0};
};

std::vector<TrajectoryEntry> read_trajectory(const std::string& path, TrajectoryFormat format);

}  // namespace longstream::eval
