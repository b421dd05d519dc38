// `longstream convert` as a subprocess: converts the golden fixtures, reports, refuses
// to overwrite without --force, and turns bad input into one line and a non-zero exit.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "engine/weights/safetensors.hpp"
#include "tests/support/cli_runner.hpp"
#include "tests/support/golden.hpp"

namespace {

namespace fs = std::filesystem;
using longstream::testing::golden_file;
using longstream::testing::golden_path;
using longstream::testing::temp_dir;

using RunResult = longstream::testing::CliResult;

RunResult convert(const std::string& args, const std::string& dir) {
  return longstream::testing::run_longstream("convert " + args, dir);
}

std::string fixture_args(const std::string& fixture, const std::string& output) {
  return "--checkpoint " + golden_path("checkpoints/" + fixture) + " --config " +
         golden_path("checkpoints/tiny_config.json") + " --output " + output;
}

size_t lines(const std::string& s) { return static_cast<size_t>(std::count(s.begin(), s.end(), '\n')); }

TEST(ConvertCli, ConvertsAndReports) {
  const std::string dir = temp_dir("cli_convert");
  const std::string out = dir + "/tiny.safetensors";
  const RunResult r = convert(fixture_args("tiny_state_dict_sampler_prefix.pt", out), dir);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(r.err.empty()) << r.err;
  EXPECT_NE(r.out.find("state dict: state_dict (stripped the 'sampler.' prefix)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("tensors written: 1104 (4079673 parameters, 16318692 bytes)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("keys ignored: 0"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("keys missing: 0"), std::string::npos) << r.out;
  const auto mine = longstream::weights::SafetensorsFile::open(out);
  const auto& golden = golden_file("tiny_weights.safetensors");
  ASSERT_EQ(mine.tensors().size(), golden.tensors().size());
  for (size_t i = 0; i < golden.tensors().size(); ++i) {
    ASSERT_EQ(mine.tensors()[i].name, golden.tensors()[i].name);
    ASSERT_EQ(std::memcmp(mine.tensors()[i].data, golden.tensors()[i].data, golden.tensors()[i].nbytes), 0);
  }
}

TEST(ConvertCli, HalfPrecision) {
  const std::string dir = temp_dir("cli_convert_f16");
  const std::string out = dir + "/tiny16.safetensors";
  const RunResult r = convert(fixture_args("tiny_bare.pt", out) + " --dtype f16", dir);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("(f16)"), std::string::npos);
  EXPECT_EQ(longstream::weights::SafetensorsFile::open(out).tensors().front().dtype, longstream::weights::DType::F16);
}

TEST(ConvertCli, RefusesToOverwriteWithoutForce) {
  const std::string dir = temp_dir("cli_convert_force");
  const std::string out = dir + "/tiny.safetensors";
  {
    std::ofstream f(out);
    f << "keep me";
  }
  const RunResult r = convert(fixture_args("tiny_bare.pt", out), dir);
  EXPECT_EQ(r.code, 1);
  EXPECT_EQ(lines(r.err), 1u) << r.err;
  EXPECT_NE(r.err.find("refusing to overwrite an existing file (use --force)"), std::string::npos) << r.err;
  EXPECT_EQ(longstream::testing::read_text(out), "keep me");
  const RunResult forced = convert(fixture_args("tiny_bare.pt", out) + " --force", dir);
  ASSERT_EQ(forced.code, 0) << forced.err;
  EXPECT_EQ(longstream::weights::SafetensorsFile::open(out).tensors().size(), 1104u);
}

TEST(ConvertCli, BadInputIsOneLineAndNonZero) {
  const std::string dir = temp_dir("cli_convert_bad");
  const std::string out = dir + "/x.safetensors";
  // Missing checkpoint file.
  RunResult r = convert("--checkpoint " + dir + "/absent.pt --output " + out, dir);
  EXPECT_EQ(r.code, 1);
  EXPECT_EQ(lines(r.err), 1u) << r.err;
  EXPECT_NE(r.err.find("absent.pt: cannot open"), std::string::npos) << r.err;
  // Truncated checkpoint.
  const std::string real = longstream::testing::read_text(golden_path("checkpoints/tiny_bare.pt"));
  {
    std::ofstream f(dir + "/cut.pt", std::ios::binary);
    f.write(real.data(), static_cast<std::streamsize>(real.size() / 3));
  }
  r = convert("--checkpoint " + dir + "/cut.pt --config " + golden_path("checkpoints/tiny_config.json") + " --output " + out, dir);
  EXPECT_EQ(r.code, 1);
  EXPECT_EQ(lines(r.err), 1u) << r.err;
  EXPECT_NE(r.err.find("cut.pt: not a ZIP archive or truncated"), std::string::npos) << r.err;
  // The tiny checkpoint does not fit the released configuration.
  r = convert("--checkpoint " + golden_path("checkpoints/tiny_bare.pt") + " --output " + out, dir);
  EXPECT_EQ(r.code, 1);
  EXPECT_EQ(lines(r.err), 1u);
  EXPECT_NE(r.err.find("checkpoint does not match the model config"), std::string::npos);
  // Bad config file.
  {
    std::ofstream f(dir + "/cfg.json");
    f << "{\"embed_dim\": 64}";
  }
  r = convert("--checkpoint " + golden_path("checkpoints/tiny_bare.pt") + " --config " + dir + "/cfg.json --output " + out, dir);
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("cfg.json: config: missing required field"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));
}

TEST(ConvertCli, UsageErrors) {
  const std::string dir = temp_dir("cli_convert_usage");
  RunResult r = convert("--output " + dir + "/x.safetensors", dir);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("give exactly one of --checkpoint FILE.pt and --random-weights"), std::string::npos) << r.err;
  r = convert(fixture_args("tiny_bare.pt", dir + "/x.safetensors") + " --dtype bf16", dir);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--dtype must be f32, f16 or int8, got 'bf16'"), std::string::npos) << r.err;
  r = convert("--help", dir);
  EXPECT_EQ(r.code, 0);
  EXPECT_NE(r.out.find("usage: longstream convert [--checkpoint FILE.pt] [--random-weights] --output FILE.safetensors"),
            std::string::npos)
      << r.out;
}

}  // namespace
