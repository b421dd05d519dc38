#pragma once
// Everything the output writers need about one processed frame, on the host.
// The run loop fills it from a finished frame; the io/ formats and writers write it.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "engine/pose/camera.hpp"

namespace longstream::io {

struct FrameResult {
  int64_t index = 0;          // 0-based index in the loaded sequence (written as "i")
  std::string stem;           // source file stem (image name) or "" for video frames
  // "<parent folder>/<file name>" of the image, or the video frame's name: how
  // poses/frames.txt names the frame (masks are matched by it); empty = stem.
  std::string source_name;
  double timestamp = 0;       // seconds (video) or the frame index; TUM trajectory column
  size_t source_index = 0;    // the frame's number in the source (file list order, captured order)
  double capture_unix_s = 0;  // when it was captured (live) or taken by the run (files), seconds since 1970
  std::optional<double> gap_before_s;  // live: the source was silent this long before this frame

  int height = 0, width = 0;  // model-input size H x W
  int source_width = 0, source_height = 0;  // decoded original image size (0: unknown)

  bool is_keyframe = false;
  float scale = 0;              // the scale head's metric scale
  pose::PoseEncoding rel_pose_enc{};  // relative encoding (translation already scaled)
  pose::CameraW2C w2c;                // absolute camera, from PoseChain + extrinsics_from_encoding
  pose::Intrinsics intrinsics;        // intrinsics_from_encoding(abs, H, W): the prediction
  // Given intrinsics mapped to model pixels (--intrinsics / --calibration): used instead
  // of the prediction for depth unprojection and exports; intri.txt keeps the prediction.
  std::optional<pose::Intrinsics> known_intrinsics;
  const pose::Intrinsics& camera_intrinsics() const { return known_intrinsics ? *known_intrinsics : intrinsics; }

  std::vector<float> depth;       // H*W metric depth (empty: not produced)
  std::vector<float> depth_conf;  // H*W (empty allowed)
  // Point-head output H*W*3. The official tensor is called world_points but the head
  // predicts camera-frame points; the writer maps them with w2c (section 10.5).
  std::vector<float> points_cam;
  std::vector<float> points_conf;  // H*W (empty allowed)
  std::vector<uint8_t> rgb;        // H*W*3 RGB8, the exported model input (section 10.7)
  std::vector<uint8_t> sky_mask;   // H*W, > 0 = keep; empty = no masking (sky or --masks)
};

}  // namespace longstream::io
