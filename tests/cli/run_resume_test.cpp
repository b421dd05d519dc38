// `longstream run --resume`: a run killed at a chosen frame (LONGSTREAM_CRASH_AT_FRAME: a
// SIGKILL of its own, as kill -9 would) and resumed from its checkpoint writes the same
// outputs as a run never interrupted: every file byte for byte, summary.json and
// frame_times.txt without their timing fields, the videos complete.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>
#include <sstream>

#include "tests/support/cli_runner.hpp"
#include "tests/support/pattern_frames.hpp"
#include "tests/support/run_folder_compare.hpp"
#include "tests/support/golden.hpp"

namespace longstream::testing {
namespace {

namespace fs = std::filesystem;

struct ResumeCase {
  const char* name;
  const char* options;
  int frames;
  std::vector<int> crash_at;      // one killed run and its resume per entry
  std::vector<int> resumes_from;  // the frames done in the checkpoint each kill left
  bool video = false;             // the frames as an MJPEG .avi instead of a folder
};

// The pattern frames as a video (its frames are skipped by decoding on a resume).
std::string write_video(const std::string& dir, int n) {
  write_frames(dir + "/frames", n);
  const std::string path = dir + "/clip.avi";
  cv::VideoWriter video(path, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 10, cv::Size(70, 56));
  for (int f = 0; f < n; ++f) {
    char name[32];
    std::snprintf(name, sizeof name, "/frames/img_%03d.png", f);
    video.write(cv::imread(dir + name));
  }
  return path;
}

// The checkpoint's run record (a JSON section) says how many frames it holds.
int frames_done(const std::string& checkpoint) {
  const std::string b = file_bytes(checkpoint), key = "\"frames_done\":";
  const size_t at = b.find(key);
  return at == std::string::npos ? -1 : std::stoi(b.substr(at + key.size()));
}

class RunResume : public ::testing::TestWithParam<ResumeCase> {};

// Killed before the first checkpoint, just after one, during a refresh (streaming) or a
// chunk (batch); resumed each time.
TEST_P(RunResume, AKilledRunResumedEqualsAnUninterruptedOne) {
  const ResumeCase& c = GetParam();
  const std::string dir = temp_dir(std::string("run_resume_") + c.name);
  std::string input = dir + "/frames";
  if (c.video) {
    input = write_video(dir, c.frames);
  } else {
    write_frames(input, c.frames);
  }
  const std::string base = "run --model " + golden_path("tiny_weights.safetensors") + " --input " + input +
                           " --size 70 --quiet --checkpoint-every 3 " + c.options;
  auto whole = run_longstream(base + " --output " + dir + "/whole --results " + dir + "/whole.jsonl", dir);
  ASSERT_EQ(whole.code, 0) << whole.err;
  EXPECT_FALSE(fs::exists(dir + "/whole/checkpoint.lsvk")) << "a finished file run keeps no checkpoint";
  for (size_t k = 0; k < c.crash_at.size(); ++k) {
    const int crash = c.crash_at[k];
    SCOPED_TRACE("killed at frame " + std::to_string(crash));
    const std::string out = dir + "/resumed_" + std::to_string(crash);
    ::setenv("LONGSTREAM_CRASH_AT_FRAME", std::to_string(crash).c_str(), 1);
    auto killed = run_longstream(base + " --output " + out + " --results " + out + ".jsonl", dir);
    ::unsetenv("LONGSTREAM_CRASH_AT_FRAME");
    ASSERT_NE(killed.code, 0) << "the run was not killed";
    ASSERT_TRUE(fs::exists(out + "/checkpoint.lsvk"));
    EXPECT_FALSE(fs::exists(out + "/summary.json"));
    EXPECT_EQ(frames_done(out + "/checkpoint.lsvk"), c.resumes_from[k]);
    auto resumed = run_longstream("run --resume " + out, dir);
    ASSERT_EQ(resumed.code, 0) << resumed.err;
    expect_same_outputs(dir + "/whole", out, size_t(c.frames));
    // The results file holds each frame once, as the uninterrupted run's (latency aside).
    std::istringstream want(file_bytes(dir + "/whole.jsonl")), got(file_bytes(out + ".jsonl"));
    std::string a, b;
    size_t lines = 0;
    while (std::getline(want, a)) {
      ASSERT_TRUE(std::getline(got, b)) << "line " << lines << " is missing";
      auto ja = nlohmann::json::parse(a), jb = nlohmann::json::parse(b);
      for (const char* key : {"latency_ms", "capture_time"}) ja.erase(key), jb.erase(key);
      EXPECT_EQ(ja, jb) << "line " << lines;
      ++lines;
    }
    EXPECT_FALSE(std::getline(got, b)) << "more lines than frames";
    EXPECT_EQ(nlohmann::json::parse(file_bytes(out + "/summary.json"))["resumes"], 1);
  }
}

INSTANTIATE_TEST_SUITE_P(
    Modes, RunResume,
    // Checkpoints every 3 frames; streaming with refreshes at frames 4 and 8; batch chunks of
    // 5 frames (the first out after frame 4).
    ::testing::Values(ResumeCase{"streaming", "--mode streaming --keyframe-stride 2 --refresh 3", 10, {1, 3, 4}, {0, 3, 3}},
                      ResumeCase{"window_f16kv", "--mode streaming --attention window --window 3 --kv-dtype f16", 9, {5},
                                 {3}},
                      ResumeCase{"batch", "--mode batch --keyframe-stride 2 --refresh 3", 12, {2, 7}, {0, 5}},
                      ResumeCase{"video", "--mode streaming --keyframe-stride 2 --refresh 3", 8, {6}, {6}, true}),
    [](const auto& info) { return std::string(info.param.name); });

TEST(RunResume, ResumeNeedsACheckpointAndKeepsTheRunsOptions) {
  const std::string dir = temp_dir("run_resume_errors");
  fs::create_directories(dir + "/empty");
  auto none = run_longstream("run --resume " + dir + "/empty", dir);
  EXPECT_EQ(none.code, 1);
  EXPECT_NE(none.err.find("has no checkpoint"), std::string::npos) << none.err;
  EXPECT_EQ(std::count(none.err.begin(), none.err.end(), '\n'), 1) << none.err;

  write_frames(dir + "/frames", 4);
  const std::string base = "run --model " + golden_path("tiny_weights.safetensors") + " --input " + dir +
                           "/frames --size 70 --quiet --mode streaming --window 3 --checkpoint-every 2 --output " +
                           dir + "/out";
  ::setenv("LONGSTREAM_CRASH_AT_FRAME", "2", 1);
  auto killed = run_longstream(base, dir);
  ::unsetenv("LONGSTREAM_CRASH_AT_FRAME");
  ASSERT_NE(killed.code, 0);
  auto conflict = run_longstream("run --resume " + dir + "/out --window 4", dir);
  EXPECT_EQ(conflict.code, 2);
  EXPECT_NE(conflict.err.find("--window 4 conflicts with the run's --window 3"), std::string::npos) << conflict.err;
  auto added = run_longstream("run --resume " + dir + "/out --no-videos", dir);
  EXPECT_EQ(added.code, 2);
  EXPECT_NE(added.err.find("started without --no-videos"), std::string::npos) << added.err;
  // The same options again, and --quiet, are fine.
  auto same = run_longstream("run --resume " + dir + "/out --window 3 --quiet", dir);
  EXPECT_EQ(same.code, 0) << same.err;
  EXPECT_TRUE(fs::exists(dir + "/out/summary.json"));
}

}  // namespace
}  // namespace longstream::testing
