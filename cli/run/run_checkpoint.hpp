#pragma once
// A resumable run's checkpoint, OUT/checkpoint.lsvk (docs/outputs.md, "Checkpoints and
// --resume"): one checkpoint container (engine/stream/checkpoint_file.hpp) holding
//   "run"      JSON: the run's options as given, frames done, where the loop was
//   "outputs"  the writers' state (RunOutputs::save: frame counts, merged clouds, the
//              byte length of every appended file
//   and the session's own sections (engine/stream/session_checkpoint.hpp); a run that has
//   not reached its first checkpoint yet holds only "run" (frames done 0).
// It is replaced atomically (a .partial file, fsync, rename), so a kill leaves the last
// complete checkpoint.
#include <chrono>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "engine/stream/checkpoint_file.hpp"
#include "engine/stream/frame_session.hpp"
#include "io/sources/live_source.hpp"

namespace longstream::cli {

std::string checkpoint_path(const std::string& out_dir);

struct RunRecord {
  std::vector<std::string> args;  // the options of `longstream run` as first given
  int64_t frames_done = 0;        // frames whose outputs are written (= frames pushed)
  int64_t height = 0, width = 0;  // model input (0 before the first frame)
  size_t resumes = 0;             // how often the run was resumed before this checkpoint
  // Live: the input gaps so far (earlier runs' too), and when the checkpoint was written
  // (the start of the gap a kill leaves).
  std::vector<io::SourceGap> gaps;
  double written_unix_s = 0;
};

// The start of a run that may be resumed: the record alone.
void write_run_record(const std::string& out_dir, const RunRecord& record);
// Between two pushes, with no frame pending in the session; `outputs` is the writers'
// state (RunOutputs::save).
void write_run_checkpoint(const std::string& out_dir, const RunRecord& record, const stream::FrameSession& session,
                          const std::string& outputs);

struct RunCheckpoint {
  RunRecord record;
  stream::CheckpointFile file;     // the session's sections (none before the first checkpoint)
  bool has_session = false;
  std::string outputs;             // the writers' state (empty without a session)
};
// Throws std::runtime_error naming the file when there is none or it cannot be read.
RunCheckpoint read_run_checkpoint(const std::string& out_dir);

// When the loop writes a checkpoint: every `every` frames when given, else after each
// keyframe refresh (the cheapest moment: the caches hold one frame) but at most every 30 s.
class CheckpointSchedule {
 public:
  CheckpointSchedule(int64_t every, const stream::SessionOptions& session);
  bool due(int64_t frames_done);
  void written(int64_t frames_done);

 private:
  int64_t every_;      // frames between checkpoints; 0: off
  bool rate_limited_;  // the default: not more often than min_interval_
  int64_t last_ = 0;  // frames done at the last checkpoint (the default's first: 1, so it falls after a refresh)
  std::chrono::steady_clock::time_point last_time_ = std::chrono::steady_clock::now();
  static constexpr double kMinIntervalS = 30;
};

}  // namespace longstream::cli
