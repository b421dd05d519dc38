#pragma once
// Starting `longstream` itself as a child process with its output in a log file, and
// waiting for whichever child ends first: the workers of `run --dataset`.
#include <sys/types.h>

#include <string>
#include <vector>

namespace longstream::cli {

// The running executable (/proc/self/exe).
std::string self_executable();

// Starts argv[0] with argv: stdin from /dev/null, stdout and stderr into `log_path`
// (truncated). Throws std::runtime_error when it cannot start.
pid_t spawn_logged(const std::vector<std::string>& argv, const std::string& log_path);

struct ChildExit {
  pid_t pid = -1;
  int code = 0;    // exit status, or 128 + signal number when killed
  bool signalled = false;
};

// Waits until one child of this process ends, for at most `seconds` (pid -1 then, also
// when there is no child at all), so the caller can do periodic work (claim heartbeats)
// in between. Throws std::runtime_error when waiting fails.
ChildExit wait_any_child_for(double seconds);

// The last non-empty line of a text file ("" when unreadable), for one-line error reports.
std::string last_line(const std::string& path);

}  // namespace longstream::cli
