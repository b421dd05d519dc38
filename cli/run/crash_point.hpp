#pragma once
// Crash injection for the resume tests: LONGSTREAM_CRASH_AT_FRAME=N makes `run` kill itself
// with SIGKILL right after the session processed frame N and before any of its outputs
// are written, as a kill -9 or a power cut at that moment would (docs/outputs.md).
#include <csignal>
#include <cstdlib>
#include <optional>
#include <string>

namespace longstream::cli {

class CrashPoint {
 public:
  CrashPoint() {
    if (const char* v = std::getenv("LONGSTREAM_CRASH_AT_FRAME")) frame_ = std::stoll(v);
  }
  void at(size_t frame) const {
    if (frame_ && int64_t(frame) == *frame_) std::raise(SIGKILL);
  }

 private:
  std::optional<int64_t> frame_;
};

}  // namespace longstream::cli
