#pragma once
// Where a run's finished frames go, in order: the latency figures, poses/frame_times.txt,
// the --results lines, the live viewer, the Foxglove feed, the run folder's writers, and
// the progress line.
//
//   RunOutputs outputs(settings, view_scene, feed, frame_count);
//   outputs.add(result, latency_ms, gpu_ms, dropped);   // per finished frame
//   outputs.close_streams();  ...  outputs.finish(summary);
#include <chrono>
#include <memory>
#include <optional>

#include <nlohmann/json.hpp>

#include "cli/latency_stats.hpp"
#include "cli/foxglove/live_feed.hpp"
#include "cli/progress.hpp"
#include "cli/run/run_settings.hpp"
#include "cli/viewer/live_scene.hpp"
#include "io/formats/frame_result.hpp"
#include "io/formats/frame_times_file.hpp"
#include "io/formats/results_stream.hpp"
#include "io/writers/sequence_writer.hpp"

namespace longstream::cli {

class RunOutputs {
 public:
  // Opens the run folder, frame_times.txt and the results target; with `state` (what
  // save() wrote) continues them where a killed run's checkpoint left them instead.
  // `started`: when the run began (summary.json's timings.first_result_s counts from it).
  // `feed`: the Foxglove feed (--foxglove) or null; it outlives this.
  RunOutputs(const RunSettings& settings, std::shared_ptr<viewer::LiveScene> view_scene, foxglove::LiveFeed* feed,
             std::optional<size_t> frame_count, std::chrono::steady_clock::time_point started,
             const std::string* state = nullptr);

  // The state a checkpoint keeps (closes the videos' current segments).
  std::string save();

  // `dropped`: frames a live source dropped so far (for the progress line and the viewer).
  void add(const io::FrameResult& result, double latency_ms, double gpu_ms, std::optional<size_t> dropped);
  // The progress line says "reconnecting (attempt N)" until the next frame.
  void reconnecting(size_t attempt);
  // After the last frame: the progress line's last word, the results and frame-time files.
  void close_streams();
  // Fills summary's figures of these outputs ("frames", "latency_ms", "timings", "results"),
  // ends the Foxglove feed (its counts: "foxglove"), writes the merged clouds and
  // summary.json, and tells the viewer.
  void finish(nlohmann::json& summary);

  size_t frames() const { return done_; }
  const LatencyStats& latency() const { return latency_; }

 private:
  std::shared_ptr<viewer::LiveScene> view_scene_;
  foxglove::LiveFeed* feed_;
  io::SequenceWriter writer_;
  io::FrameTimesFile frame_times_;
  io::ResultsStream results_;
  Progress progress_;
  LatencyStats latency_;
  size_t done_ = 0;
  double gpu_ms_ = 0;
  std::chrono::steady_clock::time_point started_;
  std::optional<double> first_result_s_;  // this process's first finished frame
};

}  // namespace longstream::cli
