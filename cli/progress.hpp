#pragma once
// One progress line for long runs: frames done / total (when known), FPS, ETA. Updated
// in place on a terminal; on a pipe or file, a plain line every few seconds.
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <optional>
#include <string>

namespace longstream::cli {

class Progress {
 public:
  Progress(std::string label, std::optional<size_t> total, bool quiet);
  void update(size_t done);
  void finish(size_t done);
  double elapsed_s() const;
  // Live sources: frames dropped so far, shown on the line.
  void set_dropped(size_t dropped) { dropped_ = dropped; }
  // The Foxglove feed: messages its slow clients missed so far (shown once there are some).
  void set_feed_dropped(uint64_t dropped) { feed_dropped_ = dropped; }
  // A live source is being reopened: the line says "reconnecting (attempt N)" at once,
  // until the next update().
  void reconnecting(size_t attempt, size_t done);

 private:
  void print(size_t done, bool final);
  std::string label_;
  std::optional<size_t> total_;
  bool quiet_, tty_;
  size_t last_done_ = 0;
  std::optional<size_t> dropped_;
  uint64_t feed_dropped_ = 0;
  size_t attempt_ = 0;  // reconnect attempt shown, 0: none
  std::chrono::steady_clock::time_point start_, last_print_;
};

}  // namespace longstream::cli
