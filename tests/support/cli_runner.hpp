#pragma once
// Runs the built `longstream` binary (or another built tool) as a subprocess, as a user
// does, and captures its exit code and output.
#include <sys/wait.h>

#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

namespace longstream::testing {

struct CliResult {
  int code = -1;
  std::string out, err;
};

inline std::string read_text(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Runs `<build dir>/<binary> args` (quote paths with spaces yourself); stdout and stderr
// go through files in `dir`.
inline CliResult run_built(const std::string& binary, const std::string& args, const std::string& dir) {
  const std::string out = dir + "/stdout.txt", err = dir + "/stderr.txt";
  const std::string cmd = std::string(LONGSTREAM_BINARY_DIR) + "/" + binary + " " + args + " > " + out + " 2> " + err +
                          " < /dev/null";
  const int status = std::system(cmd.c_str());
  CliResult r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = read_text(out);
  r.err = read_text(err);
  return r;
}

// `longstream args`.
inline CliResult run_longstream(const std::string& args, const std::string& dir) {
  return run_built("cli/longstream", args, dir);
}

}  // namespace longstream::testing
