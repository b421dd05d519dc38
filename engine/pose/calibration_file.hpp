#pragma once
// Known camera intrinsics from the command line or a calibration file (untrusted input:
// strict parsers, one error naming the line or key). Formats, detected from the content:
//   OpenCV YAML  (%YAML:1.0, a `camera_matrix` / `cameraMatrix` / `K` !!opencv-matrix with
//                rows 3, cols 3, data [9 values]; optional image_width / image_height;
//                also the plain mapping of ROS camera_info YAML files)
//   OpenCV JSON  (an object with that key: 3 x 3 nested, 9 flat, or {rows, cols, data})
//   KITTI calib.txt (the `P2:` line, or `P_rect_02:` of calib_cam_to_cam.txt; 12 values)
//   COLMAP cameras.txt (exactly one camera; SIMPLE_PINHOLE, PINHOLE, SIMPLE_RADIAL,
//                RADIAL, OPENCV or FULL_OPENCV)
// Values are returned in the OpenCV pixel convention (centre of the top-left pixel at
// (0, 0)); COLMAP's principal point (top-left corner at (0, 0)) is shifted by -0.5.
// Distortion coefficients are not applied (the images are not undistorted); `distorted`
// says whether any was non-zero so the caller can warn.
#include <stdexcept>
#include <string>
#include <string_view>

#include "engine/pose/camera.hpp"

namespace longstream::pose {

class CalibrationError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct Calibration {
  Intrinsics K;                // original-image pixels, OpenCV convention
  int width = 0, height = 0;   // image size the file declares; 0 when it has none
  bool distorted = false;      // non-zero distortion coefficients were present (ignored)
  std::string format;          // "opencv-yaml", "opencv-json", "kitti", "colmap", "list"
};

// "fx,fy,cx,cy" (four finite numbers, commas, no spaces needed).
Calibration parse_intrinsics_list(std::string_view text);

// The file's content; throws CalibrationError.
Calibration parse_calibration(std::string_view text);

}  // namespace longstream::pose
