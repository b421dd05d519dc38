#pragma once
// Runs the built `longstream` binary as a subprocess (what a user does) and captures
// its exit code and output.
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

// `args` is appended to `longstream ` as is (quote paths with spaces yourself); output
// files go to `dir`.
inline CliResult run_longstream(const std::string& args, const std::string& dir) {
  const std::string out = dir + "/stdout.txt", err = dir + "/stderr.txt";
  const std::string cmd = std::string(LONGSTREAM_BINARY_DIR) + "/cli/longstream " + args + " > " + out + " 2> " + err +
                          " < /dev/null";
  const int status = std::system(cmd.c_str());
  CliResult r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = read_text(out);
  r.err = read_text(err);
  return r;
}

}  // namespace longstream::testing
