#include "cli/run/run_checkpoint.hpp"

#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "engine/stream/session_checkpoint.hpp"
#include "io/formats/atomic_file.hpp"

namespace longstream::cli {
namespace {

std::string record_json(const RunRecord& r) {
  nlohmann::json gaps = nlohmann::json::array();
  for (const io::SourceGap& g : r.gaps)
    gaps.push_back({{"start_time", g.start_unix_s},
                    {"duration_s", g.duration_s},
                    {"cause", g.cause},
                    {"attempts", g.attempts},
                    {"resumed", g.resumed}});
  return nlohmann::json{{"format", 1},
                        {"args", r.args},
                        {"frames_done", r.frames_done},
                        {"height", r.height},
                        {"width", r.width},
                        {"resumes", r.resumes},
                        {"gaps", gaps},
                        {"written_unix_s", r.written_unix_s}}
      .dump();
}

RunRecord parse_record(const std::string& text, const std::string& path) {
  try {
    const auto j = nlohmann::json::parse(text);
    if (j.at("format").get<int>() != 1) throw std::runtime_error("another checkpoint format");
    RunRecord r;
    r.args = j.at("args").get<std::vector<std::string>>();
    r.frames_done = j.at("frames_done").get<int64_t>();
    r.height = j.at("height").get<int64_t>();
    r.width = j.at("width").get<int64_t>();
    r.resumes = j.at("resumes").get<size_t>();
    for (const auto& g : j.at("gaps"))
      r.gaps.push_back({g.at("start_time").get<double>(), g.at("duration_s").get<double>(),
                        g.at("cause").get<std::string>(), g.at("attempts").get<size_t>(), g.at("resumed").get<bool>()});
    r.written_unix_s = j.at("written_unix_s").get<double>();
    if (r.frames_done < 0) throw std::runtime_error("a negative frame count");
    return r;
  } catch (const std::exception& e) {
    throw stream::CheckpointError(path + ": the run record cannot be read (" + e.what() + ")");
  }
}

void write_atomically(const std::string& out_dir, const stream::CheckpointFile& file) {
  io::write_file_atomically(checkpoint_path(out_dir), stream::encode_checkpoint(file));
}

}  // namespace

std::string checkpoint_path(const std::string& out_dir) {
  return (std::filesystem::path(out_dir) / "checkpoint.lsvk").string();
}

void write_run_record(const std::string& out_dir, const RunRecord& record) {
  stream::CheckpointFile file;
  file.add("run", record_json(record));
  write_atomically(out_dir, file);
}

void write_run_checkpoint(const std::string& out_dir, const RunRecord& record, const stream::FrameSession& session,
                          const std::string& outputs) {
  stream::CheckpointFile file = stream::checkpoint_of(session);
  file.add("run", record_json(record));
  file.add("outputs", outputs);
  write_atomically(out_dir, file);
}

RunCheckpoint read_run_checkpoint(const std::string& out_dir) {
  const std::string path = checkpoint_path(out_dir);
  std::ifstream in(path, std::ios::binary);
  if (!in)
    throw std::runtime_error(out_dir + " has no checkpoint (" + path + " is missing; runs write one unless "
                             "--checkpoint-every 0, and remove it when they reach the end of their input)");
  RunCheckpoint c;
  try {
    c.file = stream::read_checkpoint(in);
  } catch (const stream::CheckpointError& e) {
    throw stream::CheckpointError(path + ": " + e.what());
  }
  c.record = parse_record(c.file.section("run"), path);
  for (const auto& [name, bytes] : c.file.sections) {
    if (name == "outputs") c.outputs = bytes;
    if (name == "session") c.has_session = true;
  }
  if (c.has_session && c.outputs.empty()) throw stream::CheckpointError(path + ": the writers' state is missing");
  return c;
}

CheckpointSchedule::CheckpointSchedule(int64_t every, const stream::SessionOptions& o)
    : every_(every), rate_limited_(every < 0) {
  // The refresh period: a streaming session clears its caches every refresh - 1 keyframes;
  // a batch session finishes a chunk of as many frames (its overlap frame aside).
  // Frame 0 and each refresh frame are the first of a segment: checkpoint right after them.
  if (every < 0) {
    every_ = o.keyframe_stride * std::max<int64_t>(o.refresh - 1, 1);
    last_ = 1;
  }
}

bool CheckpointSchedule::due(int64_t frames_done) {
  if (every_ <= 0 || frames_done - last_ < every_) return false;
  if (!rate_limited_) return true;
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - last_time_).count() >= kMinIntervalS;
}

void CheckpointSchedule::written(int64_t frames_done) {
  last_ = frames_done;
  last_time_ = std::chrono::steady_clock::now();
}

}  // namespace longstream::cli
