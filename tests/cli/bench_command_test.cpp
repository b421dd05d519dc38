// `longstream-bench` end to end on the tiny golden model: the JSON and CSV it writes have
// the documented fields and one row per frame, the op breakdown comes from a separate
// profiled run, and bad options are usage errors. (What it measures is not asserted:
// figures come from the harness, not from tests.)
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "tests/support/cli_runner.hpp"
#include "tests/support/golden.hpp"

namespace longstream::testing {
namespace {

CliResult run_bench(const std::string& args, const std::string& dir) {
  return run_built("benchmarks/longstream-bench", args, dir);
}

TEST(BenchCommand, WritesJsonAndCsvWithAProfiledOpBreakdown) {
  const std::string dir = temp_dir("bench");
  auto r = run_bench("--model " + golden_path("tiny_weights.safetensors") +
                         " --input-size 28x42 --frames 5 --mode stream-window --window 3 --refresh 3 --keyframe-stride 2"
                         " --profile-frames 2 --quiet --json " + dir + "/bench.json --csv " + dir + "/bench.csv",
                     dir);
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("FPS"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("GPU time per op"), std::string::npos) << r.out;
  auto j = nlohmann::json::parse(read_text(dir + "/bench.json"));
  ASSERT_EQ(j["runs"].size(), 1u);
  const auto& run = j["runs"][0];
  EXPECT_EQ(run["frames"], 5);
  EXPECT_GT(double(run["fps"]), 0.0);
  for (const char* k : {"p50", "p95", "max"}) EXPECT_GT(double(run["latency_ms"][k]), 0.0) << k;
  EXPECT_GT(double(run["peak_device_memory_bytes"]), 0.0);
  EXPECT_GT(double(run["peak_host_memory_bytes"]), 0.0);
  EXPECT_EQ(run["ops_profiled_frames"], 2);
  ASSERT_FALSE(run["ops"].empty());
  double share = 0;
  for (const auto& op : run["ops"]) share += double(op["share"]);
  EXPECT_NEAR(share, 1.0, 1e-9);
  EXPECT_EQ(j["kv_dtype"], "f32");

  std::ifstream csv(dir + "/bench.csv");
  std::string line;
  ASSERT_TRUE(std::getline(csv, line));
  EXPECT_EQ(line, "frame,latency_ms,device_memory_bytes,kv_cache_tokens");
  int rows = 0;
  while (std::getline(csv, line)) ++rows;
  EXPECT_EQ(rows, 5);
}

// Batch mode profiles one whole chunk ((refresh - 1) * stride + 1 = 3 frames here).
TEST(BenchCommand, BatchModeProfilesAWholeChunk) {
  const std::string dir = temp_dir("bench_batch");
  auto r = run_bench("--model " + golden_path("tiny_weights.safetensors") +
                         " --input-size 28x42 --frames 4 --mode batch --refresh 2 --keyframe-stride 2 --profile-frames 1"
                         " --quiet --json " + dir + "/bench.json",
                     dir);
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  auto j = nlohmann::json::parse(read_text(dir + "/bench.json"));
  const auto& run = j["runs"][0];
  EXPECT_EQ(run["frames"], 4);
  EXPECT_EQ(run["ops_profiled_frames"], 3);
  EXPECT_FALSE(run["ops"].empty());
}

// Size and mode lists run every combination on the weights loaded once (the device check's
// bench step), each run with its own size and CSV; --time-limit stops a run after its third
// frame once the time is spent, and says so.
TEST(BenchCommand, SizeAndModeListsAndTimeLimit) {
  const std::string dir = temp_dir("bench_lists");
  auto r = run_bench("--model " + golden_path("tiny_weights.safetensors") +
                         " --input-size 28x42,42x28 --frames 6 --mode stream-causal,batch --refresh 3 --keyframe-stride 2"
                         " --profile-frames 1 --time-limit 0.000001 --quiet --json " + dir + "/bench.json --csv " + dir +
                         "/bench.csv",
                     dir);
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("stopped by --time-limit"), std::string::npos) << r.out;
  auto j = nlohmann::json::parse(read_text(dir + "/bench.json"));
  ASSERT_EQ(j["runs"].size(), 4u);
  const std::vector<std::pair<int, std::string>> expected = {
      {28, "stream-causal"}, {28, "batch"}, {42, "stream-causal"}, {42, "batch"}};
  for (size_t i = 0; i < 4; ++i) {
    const auto& run = j["runs"][i];
    EXPECT_EQ(run["size"]["height"], expected[i].first) << i;
    EXPECT_EQ(run["mode"], expected[i].second) << i;
    EXPECT_EQ(run["frames_requested"], 6);
    EXPECT_EQ(run["csv"], dir + "/bench_" + std::to_string(i) + ".csv");
    EXPECT_TRUE(std::ifstream(dir + "/bench_" + std::to_string(i) + ".csv").good()) << i;
  }
  // Both stop after frame 3 (batch: finish() runs the three frames pushed as a shorter chunk).
  for (size_t i = 0; i < 4; ++i) {
    EXPECT_EQ(j["runs"][i]["frames"], 3) << i;
    EXPECT_TRUE(j["runs"][i]["time_limited"]) << i;
  }
  EXPECT_EQ(j["size"]["height"], 28);  // the first run's, as before lists existed

  auto cost = run_bench("--model " + golden_path("tiny_weights.safetensors") + " --mode cost,batch --input-size 28x42", dir);
  EXPECT_EQ(cost.code, 2) << cost.out << cost.err;
  auto limit = run_bench("--model " + golden_path("tiny_weights.safetensors") + " --time-limit soon", dir);
  EXPECT_EQ(limit.code, 2) << limit.out << limit.err;
}

TEST(BenchCommand, BadOptionsAreUsageErrors) {
  const std::string dir = temp_dir("bench_bad");
  const std::string model = " --model " + golden_path("tiny_weights.safetensors") + " --input-size 28x42";
  for (const std::string& args : {model + " --frames 0", model + " --kv-dtype f8", model + " --weights-dtype bf16",
                                  model + " --mode sideways", std::string(" --frames 2"), model + " --bogus",
                                  model + " --refresh 1", model + " --mode batch --refresh 0",
                                  model + " --mode stream-window --window 1", model + " --keyframe-stride 0",
                                  model + " --input-size 28by42"}) {
    auto r = run_bench(args, dir);
    EXPECT_EQ(r.code, 2) << args << "\n" << r.out << r.err;
    EXPECT_NE(r.err.find("usage: longstream-bench"), std::string::npos) << args << "\n" << r.err;
  }
  // The model input size was --size, which in `longstream run` is the long side.
  auto old = run_bench(" --model " + golden_path("tiny_weights.safetensors") + " --size 28x42", dir);
  EXPECT_EQ(old.code, 2) << old.out << old.err;
  EXPECT_NE(old.err.find("--input-size HxW"), std::string::npos) << old.err;
}

}  // namespace
}  // namespace longstream::testing
