// `longstream convert --random-weights`: the file it writes, given to `run --model`, gives
// exactly the outputs of `run --random-weights` with the same config and seed.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "engine/weights/safetensors.hpp"
#include "tests/support/cli_runner.hpp"
#include "tests/support/golden.hpp"

namespace longstream::testing {
namespace {

namespace fs = std::filesystem;

std::string bytes_of(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST(ConvertRandomWeights, FileGivesTheSameOutputsAsRandomWeights) {
  const std::string dir = temp_dir("convert_random");
  const std::string weights = dir + "/tiny_random.safetensors";
  auto w = run_longstream("convert --random-weights --config tiny --seed 11 --output " + weights, dir);
  ASSERT_EQ(w.code, 0) << w.out << w.err;
  EXPECT_NE(w.out.find("tensors written"), std::string::npos) << w.out;
  EXPECT_EQ(weights::SafetensorsFile::open(weights).metadata().at("random_weights_seed"), "11");
  // An existing file is kept unless --force.
  auto again = run_longstream("convert --random-weights --config tiny --output " + weights, dir);
  EXPECT_EQ(again.code, 1);
  EXPECT_NE(again.err.find("overwrite"), std::string::npos) << again.err;

  ASSERT_EQ(run_longstream("example --output " + dir + "/frames --frames 5 --width 70 --height 56", dir).code, 0);
  const std::string common = " --input " + dir + "/frames --mode streaming --keyframe-stride 2 --refresh 3 --size 70 --quiet";
  auto a = run_longstream("run --model " + weights + common + " --output " + dir + "/from_file", dir);
  ASSERT_EQ(a.code, 0) << a.err;
  auto b = run_longstream("run --random-weights --config tiny --seed 11" + common + " --output " + dir + "/random", dir);
  ASSERT_EQ(b.code, 0) << b.err;
  size_t compared = 0;
  for (const auto& e : fs::recursive_directory_iterator(dir + "/from_file")) {
    // summary.json names the model source; frame_times.txt holds wall-clock capture times.
    if (!e.is_regular_file() || e.path().filename() == "summary.json" || e.path().filename() == "frame_times.txt")
      continue;
    const fs::path other = fs::path(dir + "/random") / fs::relative(e.path(), dir + "/from_file");
    ASSERT_TRUE(fs::exists(other)) << other;
    EXPECT_EQ(bytes_of(e.path()), bytes_of(other)) << e.path();
    ++compared;
  }
  EXPECT_GT(compared, 10u);
}

TEST(ConvertRandomWeights, UsageErrors) {
  const std::string dir = temp_dir("convert_random_usage");
  EXPECT_EQ(run_longstream("convert --output " + dir + "/x.safetensors", dir).code, 2);
  EXPECT_EQ(run_longstream("convert --random-weights --checkpoint a.pt --output " + dir + "/x.safetensors", dir).code, 2);
  auto bad = run_longstream("convert --random-weights --config nope --output " + dir + "/x.safetensors", dir);
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.err.find("nope"), std::string::npos) << bad.err;
  EXPECT_FALSE(fs::exists(dir + "/x.safetensors"));
}

}  // namespace
}  // namespace longstream::testing
