// The generated bash completion (`longstream completion bash`, `longstream-bench --completion
// bash`): sourced in bash, it completes the commands, each command's options and their
// values as the option declarations say; `completion` itself stays out of `--help`.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "tests/support/cli_runner.hpp"
#include "tests/support/golden.hpp"

namespace longstream::testing {
namespace {

// What `script` completes for the command line `words` (the last word being completed),
// through bash itself: COMPREPLY, one word a line, sorted.
std::string complete(const std::string& dir, const std::string& script, const std::string& function,
                     const std::string& words) {
  const std::string script_file = dir + "/completion.bash", check = dir + "/complete.sh";
  std::ofstream(script_file) << script;
  std::ofstream(check) << "source '" << script_file << "' || exit 3\nCOMP_WORDS=(" << words
                       << ")\nCOMP_CWORD=$((${#COMP_WORDS[@]} - 1))\n" << function
                       << "\nprintf '%s\\n' \"${COMPREPLY[@]}\" | LC_ALL=C sort\n";
  const std::string out = dir + "/completed.txt";
  const int status = std::system(("cd '" + dir + "' && bash '" + check + "' > '" + out + "' 2>&1").c_str());
  EXPECT_EQ(status, 0) << read_text(out);
  return read_text(out);
}

TEST(CompletionCommand, CompletesCommandsOptionsAndTheirValues) {
  const std::string dir = temp_dir("completion_bash");
  const CliResult r = run_longstream("completion bash", dir);
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string script = r.out;
  EXPECT_EQ(complete(dir, script, "_longstream", "longstream ru"), "run\n");
  EXPECT_EQ(complete(dir, script, "_longstream", "longstream e"), "eval\nexample\nexport\n");
  EXPECT_EQ(complete(dir, script, "_longstream", "longstream run --mo"), "--mode\n--model\n");
  EXPECT_EQ(complete(dir, script, "_longstream", "longstream run --mode ''"), "batch\nstreaming\n");
  EXPECT_EQ(complete(dir, script, "_longstream", "longstream convert --dtype f"), "f16\nf32\n");
  // eval --dataset's own options too (its second option set).
  EXPECT_EQ(complete(dir, script, "_longstream", "longstream eval --pre"), "--pred\n");
  EXPECT_EQ(complete(dir, script, "_longstream", "longstream eval --no-p"), "--no-plots\n");
  // A file value: the words and the files (a folder here).
  std::filesystem::create_directories(dir + "/tiny_config_folder");
  EXPECT_EQ(complete(dir, script, "_longstream", "longstream run --config ti"), "tiny\ntiny_config_folder\n");
  // A typed value (a number) completes nothing.
  EXPECT_EQ(complete(dir, script, "_longstream", "longstream run --window ''"), "\n");
}

TEST(CompletionCommand, ListsEveryCommandOfTheHelpButItself) {
  const std::string dir = temp_dir("completion_commands");
  const CliResult help = run_longstream("--help", dir);
  ASSERT_EQ(help.code, 0);
  EXPECT_EQ(help.out.find("completion"), std::string::npos) << help.out;
  const CliResult listing = run_longstream("completion commands", dir);
  ASSERT_EQ(listing.code, 0) << listing.err;
  for (const char* command : {"convert", "devices", "eval", "example", "export", "run", "verify", "view"}) {
    EXPECT_NE(listing.out.find(std::string(command) + "\t"), std::string::npos) << command;
    EXPECT_NE(help.out.find("  " + std::string(command) + " "), std::string::npos) << command;
  }
  EXPECT_EQ(listing.out.find("completion"), std::string::npos);
  const CliResult bad = run_longstream("completion zsh", dir);
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.err.find("unknown completion 'zsh'"), std::string::npos) << bad.err;
}

TEST(CompletionCommand, BenchCompletesItsOptions) {
  const std::string dir = temp_dir("completion_bench");
  const CliResult r = run_built("benchmarks/longstream-bench", "--completion bash", dir);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(complete(dir, r.out, "_longstream_bench", "longstream-bench --mo"), "--mode\n--model\n");
  EXPECT_EQ(complete(dir, r.out, "_longstream_bench", "longstream-bench --mode stream-"),
            "stream-causal\nstream-window\n");
}

}  // namespace
}  // namespace longstream::testing
