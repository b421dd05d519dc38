#include "cli/run/run_outputs.hpp"

#include <filesystem>

#include "io/formats/result_line.hpp"

namespace longstream::cli {

RunOutputs::RunOutputs(const RunSettings& s, std::shared_ptr<viewer::LiveScene> view_scene,
                       std::optional<size_t> frame_count)
    : view_scene_(std::move(view_scene)), progress_("longstream run", frame_count, s.quiet) {
  writer_.open(s.out_dir, s.outputs);
  if (s.save_inputs) std::filesystem::create_directories(std::filesystem::path(s.out_dir) / "inputs");
  frame_times_.open((std::filesystem::path(s.out_dir) / "poses" / "frame_times.txt").string());
  if (s.results) results_.open(*s.results, s.overwrite);
}

void RunOutputs::add(const io::FrameResult& r, double ms, double gpu_ms, std::optional<size_t> dropped) {
  latency_.add(ms);
  frame_times_.add(r.index, r.source_index, r.timestamp, r.capture_unix_s, ms);
  if (results_.is_open()) results_.write(io::result_line(r, ms));
  if (view_scene_) {
    const double s = progress_.elapsed_s();
    view_scene_->add_frame(r, {s > 0 ? double(done_ + 1) / s : 0.0, ms, dropped ? *dropped : 0});
  }
  writer_.add_frame(r);
  gpu_ms_ += gpu_ms;
  if (dropped) progress_.set_dropped(*dropped);
  progress_.update(++done_);
}

void RunOutputs::reconnecting(size_t attempt) { progress_.reconnecting(attempt, done_); }

void RunOutputs::close_streams() {
  progress_.finish(done_);
  results_.close();
  frame_times_.close();
}

void RunOutputs::finish(nlohmann::json& summary) {
  const double wall = progress_.elapsed_s();
  summary["frames"] = done_;
  summary["latency_ms"] = latency_.to_json();
  summary["timings"] = {{"wall_s", wall}, {"fps", wall > 0 ? double(done_) / wall : 0.0}, {"gpu_ms_total", gpu_ms_}};
  if (results_.lines() || !results_.ok())
    summary["results"] = {{"lines", results_.lines()}, {"error", results_.error()}};
  writer_.finish(summary);
  if (view_scene_) view_scene_->finish(summary);
}

}  // namespace longstream::cli
