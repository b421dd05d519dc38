#include "cli/run/finished_frame.hpp"

namespace longstream::cli {

io::FrameResult finished_result(stream::StreamFrame&& f, FrameTag&& tag) {
  io::FrameResult r = std::move(tag.result);
  r.index = f.index;
  r.is_keyframe = f.is_keyframe;
  r.scale = f.scale;
  r.rel_pose_enc = f.rel_pose_enc;
  r.w2c = f.w2c;
  r.intrinsics = f.intrinsics;
  r.depth = std::move(f.depth);
  r.depth_conf = std::move(f.depth_conf);
  r.points_cam = std::move(f.points);
  r.points_conf = std::move(f.points_conf);
  return r;
}

}  // namespace longstream::cli
