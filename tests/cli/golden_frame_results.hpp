#pragma once
// The 20 golden stream_causal frames (56 x 70) of tiny_io.safetensors as FrameResults,
// as the streaming driver hands them to the writers (tests of the io writers).
#include <vector>

#include "io/writers/image_files.hpp"
#include "engine/preprocess/model_input_rgb8.hpp"
#include "io/formats/frame_result.hpp"
#include "engine/pose/pose_chain.hpp"
#include "tests/support/golden.hpp"

namespace longstream::testing {

inline std::vector<io::FrameResult> golden_frame_results() {
  const auto& io = longstream::testing::golden_file("tiny_io.safetensors");
  const std::string p = "stream_causal/";
  const auto rel = io.to_f32(p + "rel_pose_enc");
  const auto kf = io.to_f64("keyframe_indices");
  const auto depth = io.to_f32(p + "depth");
  const auto depth_conf = io.to_f32(p + "depth_conf");
  const auto pts = io.to_f32(p + "world_points");
  const auto pts_conf = io.to_f32(p + "world_points_conf");
  const auto images = io.to_f32("images");
  const int S = 20, H = 56, W = 70;
  const size_t n = size_t(H) * W;
  pose::PoseChain chain;
  std::vector<io::FrameResult> frames(S);
  for (int s = 0; s < S; ++s) {
    auto& f = frames[s];
    f.index = s;
    f.timestamp = s;
    f.height = H;
    f.width = W;
    for (int k = 0; k < 9; ++k) f.rel_pose_enc[k] = rel[9 * s + k];
    const auto abs = chain.add(f.rel_pose_enc, int64_t(kf[s]));
    f.w2c = pose::extrinsics_from_encoding(abs);
    f.intrinsics = pose::intrinsics_from_encoding(abs, H, W);
    f.depth.assign(depth.begin() + s * n, depth.begin() + (s + 1) * n);
    f.depth_conf.assign(depth_conf.begin() + s * n, depth_conf.begin() + (s + 1) * n);
    f.points_cam.assign(pts.begin() + 3 * s * n, pts.begin() + 3 * (s + 1) * n);
    f.points_conf.assign(pts_conf.begin() + s * n, pts_conf.begin() + (s + 1) * n);
    f.rgb = preprocess::rgb8_from_model_input(std::span<const float>(images).subspan(3 * s * n, 3 * n), H, W);
  }
  return frames;
}

}  // namespace longstream::testing
