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
#include <nlohmann/json.hpp>

#include "io/formats/frame_result.hpp"

namespace longstream::io {

// Keys in the order above; "frame" is result.index, "name" result.stem, "source_frame"
// result.source_index, "capture_time" result.capture_unix_s; width and height the model input.
nlohmann::ordered_json result_line(const FrameResult& result, double latency_ms);

}  // namespace longstream::io
