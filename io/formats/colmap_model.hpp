#pragma once
// A COLMAP sparse model (cameras, images, points3D) and its two file formats, as COLMAP
// 3.x reads them (src/base/reconstruction.cc, "Output Format" in COLMAP's docs):
//   binary: cameras.bin, images.bin, points3D.bin (little-endian)
//   text:   cameras.txt, images.txt, points3D.txt
// Pixel convention is COLMAP's: the top-left pixel's centre is (0.5, 0.5).
// Every point here has a track of one observation (the pixel it was unprojected from).
#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace longstream::io {

struct ColmapCamera {
  uint32_t id = 0;
  uint64_t width = 0, height = 0;
  double fx = 0, fy = 0, cx = 0, cy = 0;  // model PINHOLE
};

struct ColmapPoint2D {
  double x = 0, y = 0;
  int64_t point3D_id = -1;
};

struct ColmapImage {
  uint32_t id = 0, camera_id = 0;
  std::array<double, 4> qvec{1, 0, 0, 0};  // world-to-camera rotation, (w, x, y, z)
  std::array<double, 3> tvec{0, 0, 0};     // world-to-camera translation
  std::string name;                        // file under the model's images/ folder
  std::vector<ColmapPoint2D> points2D;
};

struct ColmapPoint3D {
  uint64_t id = 0;
  std::array<double, 3> xyz{0, 0, 0};
  std::array<uint8_t, 3> rgb{0, 0, 0};
  double error = 0;                        // reprojection error in pixels
  uint32_t image_id = 0, point2D_idx = 0;  // the track's one element
};

struct ColmapModel {
  std::vector<ColmapCamera> cameras;
  std::vector<ColmapImage> images;
  std::vector<ColmapPoint3D> points;
};

// Writes the three files into `sparse_dir` (which must exist), each whole or not at all
// (atomic_file.hpp); a failed write is a WriteFailed.
void write_colmap_binary(const ColmapModel& model, const std::string& sparse_dir);
void write_colmap_text(const ColmapModel& model, const std::string& sparse_dir);

// Hamilton quaternion (w, x, y, z), w >= 0, unit length, of a rotation matrix (row-major).
std::array<double, 4> rotation_to_colmap_quaternion(const std::array<double, 9>& R);

}  // namespace longstream::io
