#pragma once
// Clean stop on SIGINT / SIGTERM for long runs. The first signal only raises a flag that
// the frame loop polls between frames (so the frame in flight finishes and every output is
// written); a second signal ends the process at once with exit code 128 + signal.
//
//   StopSignal stop;                      // installs the handlers; the destructor restores them
//   while (!stop.requested()) { ... }
//   if (stop.requested()) summary["interrupted"] = true, exit code stop.exit_code();
//
// One instance at a time. SIGPIPE is ignored while it lives, so a results reader that goes
// away is a write error (EPIPE) instead of a silent kill.
#include <string>

namespace longstream::cli {

// Exit codes of `longstream run` (docs/outputs.md).
constexpr int kExitStalled = 3;      // a live source sent nothing for --stall-timeout; outputs written
constexpr int kExitWriteFailed = 4;  // an output could not be written (io::WriteFailed); earlier files are whole

class StopSignal {
 public:
  StopSignal();
  ~StopSignal();
  StopSignal(const StopSignal&) = delete;
  StopSignal& operator=(const StopSignal&) = delete;

  bool requested() const;
  int signal_number() const;  // 0 while none came
  std::string signal_name() const;  // "SIGINT", "SIGTERM" or ""
  int exit_code() const { return 128 + signal_number(); }  // 130 for SIGINT, 143 for SIGTERM
};

// The flag alone, for code that must not depend on the handler object (the capture
// thread's waits poll it).
bool stop_requested();

}  // namespace longstream::cli
