// `longstream run` on a live network source without hardware: a local MJPEG-over-HTTP
// server (127.0.0.1, ephemeral port) streams faster than the tiny golden model runs on
// lavapipe. Checked: dropped frames are counted, one JSON line per processed frame, the
// latencies; --no-drop drops nothing; SIGINT mid-run leaves playable MP4s, summary.json and
// merged PLYs whose header matches their data; a source that dies or stalls still ends
// with the outputs written.
#include <gtest/gtest.h>

#include <csignal>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>
#include <sstream>

#include "io/formats/ply_file.hpp"
#include "tests/cli/live_run_checks.hpp"
#include "tests/support/cli_process.hpp"
#include "tests/support/device_fixture.hpp"
#include "tests/support/golden.hpp"
#include "tests/support/json_lines.hpp"
#include "tests/support/mjpeg_server.hpp"

namespace longstream::testing {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

// The number of frames OpenCV decodes from an MP4 (0 when it cannot open it).
int video_frames(const std::string& path) {
  cv::VideoCapture cap(path);
  if (!cap.isOpened()) return 0;
  int n = 0;
  for (cv::Mat m; cap.read(m);) ++n;
  return n;
}

// A merged PLY's "element vertex N" and its data: N records of 15 bytes after the header.
void expect_ply_consistent(const std::string& path) {
  const std::string t = read_text(path);
  const size_t e = t.find("element vertex "), h = t.find("end_header\n");
  ASSERT_NE(e, std::string::npos) << path;
  ASSERT_NE(h, std::string::npos) << path;
  const size_t n = std::stoul(t.substr(e + 15));
  EXPECT_GT(n, 0u) << path;
  EXPECT_EQ(t.size() - (h + 11), n * 15) << path;
  EXPECT_EQ(io::read_ply(path).size(), n) << path;
}

TEST_F(DeviceTest, RunLiveDropsFramesAndStreamsOneResultLinePerFrame) {
  const std::string dir = temp_dir("run_live_drop");
  MjpegServer server({.fps = 60, .frames = 0});
  CliProcess p("cli/longstream", run_args(server.url(), dir + "/out", {"--max-frames", "6", "--results", dir + "/r.jsonl"}),
               dir);
  ASSERT_EQ(p.wait(), 0) << p.err();
  expect_no_validation_messages(p.err());
  const auto summary = nlohmann::json::parse(read_text(dir + "/out/summary.json"));
  const auto lines = read_json_lines(dir + "/r.jsonl");
  EXPECT_EQ(summary["frames"], 6);
  ASSERT_EQ(lines.size(), 6u);
  expect_lines_match_outputs(lines, dir + "/out");
  // The keyframe schedule counts processed frames (--keyframe-stride 4), not captured ones.
  for (size_t i = 0; i < lines.size(); ++i) EXPECT_EQ(lines[i]["keyframe"], i % 4 == 0) << i;
  EXPECT_EQ(summary["live"], true);
  EXPECT_EQ(summary["interrupted"], false);
  EXPECT_EQ(summary["stop_reason"], "max frames");
  EXPECT_GT(summary["frames_dropped"].get<int>(), 0) << summary.dump();
  EXPECT_GE(summary["frames_captured"].get<int>(), summary["frames_dropped"].get<int>() + 6);
  // The statistics are those of the lines.
  const auto& lat = summary["latency_ms"];
  EXPECT_EQ(lat["frames"], 6);
  double max_ms = 0;
  for (const auto& l : lines) max_ms = std::max(max_ms, l["latency_ms"].get<double>());
  EXPECT_DOUBLE_EQ(lat["max_ms"].get<double>(), max_ms);
  EXPECT_LE(lat["p50_ms"].get<double>(), lat["p95_ms"].get<double>());
  EXPECT_GT(summary["timings"]["fps"].get<double>(), 0);
  // The first frame's results came after the device, the model and the first frame's latency.
  ASSERT_TRUE(summary["timings"].contains("first_result_s")) << summary.dump();
  EXPECT_GT(summary["timings"]["first_result_s"].get<double>() * 1000, lines.front()["latency_ms"].get<double>());
  // Live: no per-frame dense files, but the previews and merged clouds.
  EXPECT_FALSE(fs::exists(dir + "/out/depth/dpt"));
  EXPECT_FALSE(fs::exists(dir + "/out/images/rgb"));
  EXPECT_FALSE(fs::exists(dir + "/out/points/point_head"));
  EXPECT_EQ(video_frames(dir + "/out/images/rgb.mp4"), 6);
  expect_ply_consistent(dir + "/out/points/point_head_full.ply");
}

// (--no-reconnect: the end of the stream ends the run, as before reconnecting existed.)
TEST_F(DeviceTest, RunLiveNoDropProcessesEveryFrameUntilTheStreamEnds) {
  const std::string dir = temp_dir("run_live_nodrop");
  MjpegServer server({.fps = 60, .frames = 8});
  // Result lines on standard output: nothing else goes there.
  CliProcess p("cli/longstream", run_args(server.url(), dir + "/out", {"--no-drop", "--no-reconnect", "--results", "-"}),
               dir);
  ASSERT_EQ(p.wait(), 0) << p.err();
  expect_no_validation_messages(p.err());
  EXPECT_NE(p.err().find("the stream ended after 8 frames"), std::string::npos) << p.err();
  const auto summary = nlohmann::json::parse(read_text(dir + "/out/summary.json"));
  EXPECT_EQ(summary["frames"], 8);
  EXPECT_EQ(summary["frames_dropped"], 0);
  EXPECT_EQ(summary["frames_captured"], 8);
  EXPECT_EQ(summary["stop_reason"], "source ended: the stream ended");
  EXPECT_EQ(summary["settings"]["reconnect"], false);
  EXPECT_FALSE(summary.contains("reconnects"));
  EXPECT_EQ(server.connections(), 1);
  const auto lines = read_json_lines(dir + "/stdout.txt");
  ASSERT_EQ(lines.size(), 8u);
  for (const auto& l : lines) EXPECT_FALSE(l.contains("gap_before_s"));
  for (size_t i = 0; i < 8; ++i) EXPECT_EQ(lines[i]["source_frame"], i);
  expect_lines_match_outputs(lines, dir + "/out");
}

// SIGINT while frames are being processed: the frame in flight finishes and every output
// a finished run writes is there and readable.
TEST_F(DeviceTest, RunLiveStopsCleanlyOnSigint) {
  const std::string dir = temp_dir("run_live_sigint");
  MjpegServer server({.fps = 30, .frames = 0});
  CliProcess p("cli/longstream", run_args(server.url(), dir + "/out", {"--results", dir + "/r.jsonl"}), dir);
  const auto deadline = std::chrono::steady_clock::now() + 120s;
  while (count_lines(dir + "/r.jsonl") < 3 && p.running() && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(20ms);
  ASSERT_TRUE(p.running()) << p.err();
  p.signal(SIGINT);
  ASSERT_EQ(p.wait(), 130) << p.err();
  expect_no_validation_messages(p.err());
  EXPECT_NE(p.err().find("stopping after the frame in flight"), std::string::npos) << p.err();
  const auto summary = nlohmann::json::parse(read_text(dir + "/out/summary.json"));
  EXPECT_EQ(summary["interrupted"], true);
  EXPECT_EQ(summary["stop_reason"], "interrupted by SIGINT");
  const int frames = summary["frames"];
  EXPECT_GE(frames, 3);
  const auto lines = read_json_lines(dir + "/r.jsonl");
  EXPECT_EQ(int(lines.size()), frames);
  expect_lines_match_outputs(lines, dir + "/out");
  EXPECT_EQ(int(count_lines(dir + "/out/poses/abs_pose.txt")), frames + 1);  // + header
  EXPECT_EQ(video_frames(dir + "/out/images/rgb.mp4"), frames);
  EXPECT_EQ(video_frames(dir + "/out/depth/dpt_plasma.mp4"), frames);
  expect_ply_consistent(dir + "/out/points/point_head_full.ply");
  expect_ply_consistent(dir + "/out/points/dpt_unproj_full.ply");
  EXPECT_TRUE(fs::exists(dir + "/out/poses/trajectory.png"));
  EXPECT_EQ(int(count_lines(dir + "/out/poses/frame_times.txt")), frames + 1);
  EXPECT_EQ(summary["outputs"]["point_head_full_points"], frames * 70 * 56);
}

// The same clean stop for a file input (the README example's Ctrl-C used to leave MP4s
// without their index and no summary): per-frame files, videos and clouds all agree.
TEST_F(DeviceTest, RunOnFilesStopsCleanlyOnSigint) {
  const std::string dir = temp_dir("run_files_sigint");
  fs::create_directories(dir + "/frames");
  for (size_t n = 0; n < 200; ++n) {
    char name[32];
    std::snprintf(name, sizeof name, "/frames/img_%03zu.png", n);
    cv::imwrite(dir + name, MjpegServer::pattern(n, 70, 56));
  }
  CliProcess p("cli/longstream", run_args(dir + "/frames", dir + "/out", {"--results", dir + "/r.jsonl"}), dir);
  const auto deadline = std::chrono::steady_clock::now() + 120s;
  while (count_lines(dir + "/r.jsonl") < 3 && p.running() && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(5ms);
  ASSERT_TRUE(p.running()) << p.err();
  p.signal(SIGINT);
  ASSERT_EQ(p.wait(), 130) << p.err();
  expect_no_validation_messages(p.err());
  const auto summary = nlohmann::json::parse(read_text(dir + "/out/summary.json"));
  EXPECT_EQ(summary["interrupted"], true);
  EXPECT_EQ(summary["live"], false);
  EXPECT_EQ(summary["frames_dropped"], 0);
  const int frames = summary["frames"];
  EXPECT_GE(frames, 3);
  EXPECT_LT(frames, 200);
  const auto lines = read_json_lines(dir + "/r.jsonl");
  ASSERT_EQ(int(lines.size()), frames);
  expect_lines_match_outputs(lines, dir + "/out");
  for (int i = 0; i < frames; ++i) EXPECT_EQ(lines[size_t(i)]["source_frame"], i);
  char last[64];
  std::snprintf(last, sizeof last, "/out/depth/dpt/frame_%06d.npy", frames - 1);
  EXPECT_TRUE(fs::exists(dir + last)) << "files: per-frame outputs on by default";
  std::snprintf(last, sizeof last, "/out/depth/dpt/frame_%06d.npy", frames);
  EXPECT_FALSE(fs::exists(dir + last));
  EXPECT_EQ(video_frames(dir + "/out/images/rgb.mp4"), frames);
  EXPECT_EQ(video_frames(dir + "/out/depth/dpt_plasma.mp4"), frames);
  expect_ply_consistent(dir + "/out/points/point_head_full.ply");
  expect_ply_consistent(dir + "/out/points/dpt_unproj_full.ply");
}

// A second signal does not wait for anything.
TEST_F(DeviceTest, RunLiveSecondSignalAbortsAtOnce) {
  const std::string dir = temp_dir("run_live_abort");
  MjpegServer server({.fps = 30, .frames = 0});
  CliProcess p("cli/longstream", run_args(server.url(), dir + "/out", {"--results", dir + "/r.jsonl"}), dir);
  const auto deadline = std::chrono::steady_clock::now() + 120s;
  while (count_lines(dir + "/r.jsonl") < 1 && p.running() && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(20ms);
  ASSERT_TRUE(p.running()) << p.err();
  p.signal(SIGTERM);
  // The second once the first was taken (two pending signals would merge into one); the
  // clean stop still has the frame in flight and every output ahead of it.
  while (p.err().find("stopping after the frame in flight") == std::string::npos && p.running())
    std::this_thread::sleep_for(1ms);
  p.signal(SIGTERM);
  EXPECT_EQ(p.wait(10s), 143) << p.err();
  EXPECT_FALSE(fs::exists(dir + "/out/summary.json"));
  EXPECT_NE(p.err().find("aborted by a second signal"), std::string::npos) << p.err();
}

// The source dies mid-stream (connection cut in the middle of a frame) or stalls: without
// reconnecting, the run ends with its outputs and says why.
TEST_F(DeviceTest, RunLiveSourceThatDiesOrStallsStillWritesTheOutputs) {
  const std::string dir = temp_dir("run_live_dies");
  {
    MjpegServer server({.fps = 60, .frames = 5, .cut_mid_frame = true});
    CliProcess p("cli/longstream", run_args(server.url(), dir + "/cut", {"--no-drop", "--no-reconnect"}), dir);
    ASSERT_EQ(p.wait(), 0) << p.err();
    EXPECT_NE(p.err().find(server.url() + ": the stream ended after"), std::string::npos) << p.err();
    const auto summary = nlohmann::json::parse(read_text(dir + "/cut/summary.json"));
    EXPECT_GE(summary["frames"].get<int>(), 5);
    EXPECT_EQ(video_frames(dir + "/cut/images/rgb.mp4"), summary["frames"].get<int>());
    expect_ply_consistent(dir + "/cut/points/point_head_full.ply");
  }
  {
    MjpegServer server({.fps = 60, .frames = 4, .stall_at_end = true});
    CliProcess p("cli/longstream",
                 run_args(server.url(), dir + "/stall", {"--no-drop", "--no-reconnect", "--stall-timeout", "1"}), dir);
    ASSERT_EQ(p.wait(), 3) << p.err();
    EXPECT_NE(p.err().find("no frame for 1 s, stopping (--stall-timeout)"), std::string::npos) << p.err();
    const auto summary = nlohmann::json::parse(read_text(dir + "/stall/summary.json"));
    EXPECT_EQ(summary["stop_reason"], "stalled");
    EXPECT_EQ(summary["frames"], 4);
    EXPECT_EQ(video_frames(dir + "/stall/images/rgb.mp4"), 4);
  }
}

}  // namespace
}  // namespace longstream::testing
