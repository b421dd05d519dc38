#pragma once
// A small run folder written by the real SequenceWriter from made-up frames (no device), with
// values the viewer tests can predict: F frames of H x W pixels, camera k at x = k, depth
// 2 + pixel/100, confidences (p mod 10) / 2 for the depth and (p mod 7) / 2 for the points.
#include <nlohmann/json.hpp>
#include <string>

#include "io/writers/sequence_writer.hpp"

namespace longstream::testing {

struct TestRun {
  int frames = 3, height = 6, width = 8;
  bool frame_files = true;
};

inline io::FrameResult test_frame(const TestRun& t, int64_t k) {
  io::FrameResult f;
  f.index = k;
  f.stem = "frame_" + std::to_string(k);
  f.height = t.height;
  f.width = t.width;
  f.w2c.t = {-float(k), 0, 0};
  f.intrinsics = {8, 8, float(t.width) / 2, float(t.height) / 2};
  const size_t n = size_t(t.height * t.width);
  for (size_t p = 0; p < n; ++p) {
    const float d = 2.0f + float(p) / 100.0f;
    f.depth.push_back(d);
    f.depth_conf.push_back(float(p % 10) / 2.0f);
    const float u = float(p % size_t(t.width)), v = float(p / size_t(t.width));
    f.points_cam.insert(f.points_cam.end(), {(u - 4) / 8 * d, (v - 3) / 8 * d, d});
    f.points_conf.push_back(float(p % 7) / 2.0f);
    f.rgb.insert(f.rgb.end(), {uint8_t(30 * k), uint8_t(p), uint8_t(255 - p)});
  }
  return f;
}

// Writes the run into `dir` (which must not exist or be empty).
inline void write_test_run(const std::string& dir, const TestRun& t) {
  io::OutputOptions o;
  o.save_videos = false;
  o.save_depth = o.save_depth_previews = o.save_images = o.save_frame_points = t.frame_files;
  io::SequenceWriter w;
  w.open(dir, o);
  for (int k = 0; k < t.frames; ++k) w.add_frame(test_frame(t, k));
  nlohmann::json summary = {{"frames", t.frames},
                            {"device", "test"},
                            {"timings", {{"fps", 12.5}}},
                            {"settings", {{"model_input", {{"height", t.height}, {"width", t.width}}}}}};
  w.finish(summary);
}

}  // namespace longstream::testing
