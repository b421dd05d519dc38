#pragma once
// One finished frame, with the values `longstream run` writes for it (docs/outputs.md).
// Matrices are row-major; world is the first frame's camera; translations and points are in
// the units of the CLI's pose files and point clouds.
#include <array>
#include <cstdint>
#include <vector>

#include "longstream/export.hpp"

namespace longstream {

struct FrameResult {
  int64_t index = 0;        // 0-based, in push order
  bool is_keyframe = false;
  int64_t reference = 0;    // the keyframe this frame's pose was predicted against
  int height = 0, width = 0;  // model resolution (after preprocessing)

  std::array<double, 16> camera_to_world{};  // 4x4
  std::array<double, 16> world_to_camera{};  // 4x4
  // 3x3 K in model pixels: focal lengths from the predicted field of view, (cx, cy) =
  // (width/2, height/2) as the official code; depth_points puts pixel u at coordinate u.
  std::array<double, 9> intrinsics{};
  double scale = 0;                          // the scale head's metric scale

  // Empty when the session was started with dense_outputs = false.
  std::vector<float> depth;              // [height, width]
  std::vector<float> depth_confidence;   // [height, width]
  std::vector<float> points;             // [height, width, 3] world, from the point head
  std::vector<float> points_confidence;  // [height, width]
  std::vector<uint8_t> rgb;              // [height, width, 3] the model input; empty for tensor pushes
};

// The depth map unprojected through intrinsics and camera_to_world: [height, width, 3] world
// points, as the CLI's points/dpt_unproj outputs. Throws InvalidArgument without depth.
LONGSTREAM_API std::vector<float> depth_points(const FrameResult& frame);

}  // namespace longstream
