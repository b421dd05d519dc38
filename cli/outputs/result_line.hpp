#pragma once
// One frame's result as the JSON object `longstream run --results` writes on one line
// (docs/outputs.md, "Results as they happen"):
//   {"frame": 12, "source_frame": 57, "name": "frame_000057", "timestamp": 1.9,
//    "capture_time": 1765830000.25, "latency_ms": 84.2, "keyframe": false,
//    "c2w": [[r00, r01, r02, tx], [..], [..], [0, 0, 0, 1]],
//    "intrinsics": {"fx": .., "fy": .., "cx": .., "cy": .., "width": W, "height": H},
//    "scale": 1.0}
// plus "gap_before_s": 6.3 (last) on the first frame after a live source reconnected:
// how long the source was silent before it.
// c2w is the camera-to-world motion derived in float64 from the float32 w2c, as in
// poses/trajectory_tum.txt.
#include <cstdint>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "engine/pose/camera.hpp"

namespace longstream::cli {

struct ResultLineFields {
  int64_t frame = 0;         // index among the processed frames (the output files' number)
  size_t source_frame = 0;   // number of the frame in the source (captured order / file list)
  std::string name;
  double timestamp = 0;      // source timestamp, seconds
  double capture_time = 0;   // capture moment, seconds since 1970
  double latency_ms = 0;     // capture to result
  bool keyframe = false;
  pose::CameraW2C w2c;
  pose::Intrinsics intrinsics;
  int width = 0, height = 0;  // model input
  float scale = 0;
  std::optional<double> gap_before_s;  // Frame::gap_before_s
};

// Keys in the order above.
nlohmann::ordered_json result_line(const ResultLineFields& fields);

}  // namespace longstream::cli
