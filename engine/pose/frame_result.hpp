#pragma once
// Everything the output writers need about one processed frame, on the host.
// The streaming / batch drivers fill it; cli/outputs writes it (see SequenceWriter).
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "engine/pose/camera.hpp"

namespace longstream::pose {

struct FrameResult {
  int64_t index = 0;          // 0-based index in the loaded sequence (written as "i")
  std::string stem;           // source file stem (image name) or "" for video frames
  double timestamp = 0;       // seconds (video) or the frame index; TUM trajectory column

  int height = 0, width = 0;  // model-input size H x W

  PoseEncoding rel_pose_enc{};  // relative encoding (translation already scaled)
  CameraW2C w2c;                // absolute camera, from PoseChain + extrinsics_from_encoding
  Intrinsics intrinsics;        // intrinsics_from_encoding(abs, H, W)

  std::vector<float> depth;       // H*W metric depth (empty: not produced)
  std::vector<float> depth_conf;  // H*W (empty allowed)
  // Point-head output H*W*3. The official tensor is called world_points but the head
  // predicts camera-frame points; the writer maps them with w2c (section 10.5).
  std::vector<float> points_cam;
  std::vector<float> points_conf;  // H*W (empty allowed)
  std::vector<uint8_t> rgb;        // H*W*3 RGB8, the exported model input (section 10.7)
  std::vector<uint8_t> sky_mask;   // H*W, > 0 = keep; empty = no masking
};

}  // namespace longstream::pose
