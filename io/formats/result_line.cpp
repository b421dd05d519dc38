#include "io/formats/result_line.hpp"

namespace longstream::io {

nlohmann::ordered_json result_line(const FrameResult& f, double latency_ms) {
  const pose::RigidC2W c2w = pose::camera_to_world(f.w2c);
  nlohmann::ordered_json m = nlohmann::ordered_json::array();
  for (int r = 0; r < 3; ++r)
    m.push_back({c2w.R[3 * r], c2w.R[3 * r + 1], c2w.R[3 * r + 2], c2w.position[r]});
  m.push_back({0.0, 0.0, 0.0, 1.0});
  nlohmann::ordered_json line = {{"frame", f.index},
                                 {"source_frame", f.source_index},
                                 {"name", f.stem},
                                 {"timestamp", f.timestamp},
                                 {"capture_time", f.capture_unix_s},
                                 {"latency_ms", latency_ms},
                                 {"keyframe", f.is_keyframe},
                                 {"c2w", m},
                                 {"intrinsics",
                                  {{"fx", f.intrinsics.fx},
                                   {"fy", f.intrinsics.fy},
                                   {"cx", f.intrinsics.cx},
                                   {"cy", f.intrinsics.cy},
                                   {"width", f.width},
                                   {"height", f.height}}},
                                 {"scale", f.scale}};
  if (f.gap_before_s) line["gap_before_s"] = *f.gap_before_s;
  return line;
}

}  // namespace longstream::io
