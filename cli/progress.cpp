#include "cli/progress.hpp"

#include <unistd.h>

namespace longstream::cli {

Progress::Progress(std::string label, std::optional<size_t> total, bool quiet)
    : label_(std::move(label)), total_(total), quiet_(quiet), tty_(isatty(fileno(stderr)) != 0) {
  start_ = last_print_ = std::chrono::steady_clock::now();
}

double Progress::elapsed_s() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

void Progress::update(size_t done) {
  attempt_ = 0;  // frames again
  if (quiet_) return;
  auto now = std::chrono::steady_clock::now();
  double since = std::chrono::duration<double>(now - last_print_).count();
  if (since < (tty_ ? 0.2 : 5.0)) return;
  last_print_ = now;
  print(done, false);
}

void Progress::reconnecting(size_t attempt, size_t done) {
  attempt_ = attempt;
  if (quiet_) return;
  last_print_ = std::chrono::steady_clock::now();
  print(done, false);
}

void Progress::finish(size_t done) {
  attempt_ = 0;
  if (quiet_ || (!tty_ && done == last_done_ && done > 0)) return;  // that line is already out
  print(done, true);
}

void Progress::print(size_t done, bool final) {
  last_done_ = done;
  double t = elapsed_s(), fps = t > 0 ? double(done) / t : 0;
  char line[256];
  int n = std::snprintf(line, sizeof line, "%s: %zu", label_.c_str(), done);
  if (total_) n += std::snprintf(line + n, sizeof line - size_t(n), "/%zu frames", *total_);
  else n += std::snprintf(line + n, sizeof line - size_t(n), " frames");
  if (dropped_) n += std::snprintf(line + n, sizeof line - size_t(n), " (%zu dropped)", *dropped_);
  n += std::snprintf(line + n, sizeof line - size_t(n), ", %.2f FPS, %.1f s", fps, t);
  if (feed_dropped_)
    n += std::snprintf(line + n, sizeof line - size_t(n), ", foxglove feed: %llu dropped",
                       static_cast<unsigned long long>(feed_dropped_));
  if (total_ && !final && fps > 0 && *total_ > done)
    n += std::snprintf(line + n, sizeof line - size_t(n), ", ETA %.0f s", double(*total_ - done) / fps);
  if (attempt_) std::snprintf(line + n, sizeof line - size_t(n), ", reconnecting (attempt %zu)", attempt_);
  if (tty_) std::fprintf(stderr, "\r%s\033[K%s", line, final ? "\n" : "");
  else std::fprintf(stderr, "%s\n", line);
  std::fflush(stderr);
}

}  // namespace longstream::cli
