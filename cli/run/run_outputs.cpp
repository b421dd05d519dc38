#include "cli/run/run_outputs.hpp"

#include <filesystem>
#include <sstream>

#include "io/formats/result_line.hpp"
#include "io/formats/writer_state.hpp"

namespace longstream::cli {

RunOutputs::RunOutputs(const RunSettings& s, std::shared_ptr<viewer::LiveScene> view_scene, foxglove::LiveFeed* feed,
                       std::optional<size_t> frame_count, std::chrono::steady_clock::time_point started,
                       const std::string* state)
    : view_scene_(std::move(view_scene)), feed_(feed), progress_("longstream run", frame_count, s.quiet), started_(started) {
  const std::string frame_times = (std::filesystem::path(s.out_dir) / "poses" / "frame_times.txt").string();
  if (state) {
    std::istringstream in(*state);
    io::StateIn header(in);
    header.tag("RUNO");
    done_ = header.get<uint64_t>();
    gpu_ms_ = header.get<double>();
    for (double ms : header.vec<double>()) latency_.add(ms);
    writer_.resume(s.out_dir, s.outputs, in);
    frame_times_.restore(frame_times, in);
    if (s.results) results_.restore(*s.results, in);
    progress_.update(done_);
  } else {
    writer_.open(s.out_dir, s.outputs);
    frame_times_.open(frame_times);
    if (s.results) results_.open(*s.results, s.overwrite || s.resume.has_value());
  }
  if (s.save_inputs) std::filesystem::create_directories(std::filesystem::path(s.out_dir) / "inputs");
}

std::string RunOutputs::save() {
  std::ostringstream out;
  io::StateOut header(out);
  header.tag("RUNO");
  header.put<uint64_t>(done_);
  header.put<double>(gpu_ms_);
  header.vec(latency_.values());
  writer_.save(out);
  frame_times_.save(out);
  if (results_.is_open()) results_.save(out);
  return out.str();
}

void RunOutputs::add(const io::FrameResult& r, double ms, double gpu_ms, std::optional<size_t> dropped) {
  if (!first_result_s_)
    first_result_s_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - started_).count();
  latency_.add(ms);
  frame_times_.add(r.index, r.source_index, r.timestamp, r.capture_unix_s, ms);
  if (results_.is_open()) results_.write(io::result_line(r, ms));
  if (view_scene_) {
    const double s = progress_.elapsed_s();
    view_scene_->add_frame(r, {s > 0 ? double(done_ + 1) / s : 0.0, ms, dropped ? *dropped : 0});
  }
  if (feed_) {
    feed_->add(r);
    progress_.set_feed_dropped(feed_->dropped());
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
  // From the command's start (device, model, pipelines included) to the first frame's results.
  if (first_result_s_) summary["timings"]["first_result_s"] = *first_result_s_;
  if (results_.lines() || !results_.ok())
    summary["results"] = {{"lines", results_.lines()}, {"error", results_.error()}};
  if (feed_) feed_->finish(summary);
  writer_.finish(summary);
  if (view_scene_) view_scene_->finish(summary);
}

}  // namespace longstream::cli
