// FrameResult's values, and depth_points (longstream/frame_result.hpp): the same functions
// as the CLI's pose files and point clouds, so they are equal bit for bit.
#include <string>

#include "engine/api/frame_conversion.hpp"
#include "engine/pose/camera.hpp"
#include "engine/pose/unproject.hpp"
#include "longstream/error.hpp"

namespace longstream {
namespace api {

FrameResult to_frame_result(stream::StreamFrame&& f, int height, int width, std::vector<uint8_t>&& rgb) {
  FrameResult r;
  r.index = f.index;
  r.is_keyframe = f.is_keyframe;
  r.reference = f.reference;
  r.height = height;
  r.width = width;
  // camera_to_world in float64 from the float32 w2c, as trajectory_kitti.txt and --results.
  const pose::RigidC2W c2w = pose::camera_to_world(f.w2c);
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      r.camera_to_world[4 * i + j] = c2w.R[3 * i + j];
      r.world_to_camera[4 * i + j] = f.w2c.R[3 * i + j];
    }
    r.camera_to_world[4 * i + 3] = c2w.position[i];
    r.world_to_camera[4 * i + 3] = f.w2c.t[i];
  }
  r.camera_to_world[15] = r.world_to_camera[15] = 1;
  const auto K = f.intrinsics.as_3x3();
  for (int i = 0; i < 9; ++i) r.intrinsics[i] = K[i];
  r.scale = f.scale;
  r.depth = std::move(f.depth);
  r.depth_confidence = std::move(f.depth_conf);
  // The point head predicts camera-frame points; the CLI's point_head clouds map them so.
  if (!f.points.empty()) r.points = pose::camera_points_to_world(f.points, f.w2c);
  r.points_confidence = std::move(f.points_conf);
  r.rgb = std::move(rgb);
  return r;
}

}  // namespace api

// The float32 camera and intrinsics the engine computed are held exactly as doubles, so
// converting back gives the values the CLI's dpt_unproj clouds were computed from.
std::vector<float> depth_points(const FrameResult& frame) {
  const size_t n = size_t(frame.height > 0 ? frame.height : 0) * size_t(frame.width > 0 ? frame.width : 0);
  if (frame.depth.empty()) throw InvalidArgument("depth_points: the frame has no depth (dense_outputs = false?)");
  if (n == 0 || frame.depth.size() != n)
    throw InvalidArgument("depth_points: depth has " + std::to_string(frame.depth.size()) + " values, expected " +
                          std::to_string(frame.height) + " x " + std::to_string(frame.width));
  pose::CameraW2C w2c;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) w2c.R[3 * i + j] = float(frame.world_to_camera[4 * i + j]);
    w2c.t[i] = float(frame.world_to_camera[4 * i + 3]);
  }
  pose::Intrinsics K;
  K.fx = float(frame.intrinsics[0]);
  K.cx = float(frame.intrinsics[2]);
  K.fy = float(frame.intrinsics[4]);
  K.cy = float(frame.intrinsics[5]);
  return pose::unproject_depth_to_world(frame.depth, frame.height, frame.width, K, w2c);
}

}  // namespace longstream
