// `longstream run` reconnecting live sources (issue 25 section 1), each server started by
// the test on 127.0.0.1 and stopped by it: the in-test MJPEG server and GStreamer's RTSP
// server stopped mid-run and restarted on the same port (the run goes on: indices continue,
// the gap is reported, the first frame after it is a keyframe, exit 0 at --max-frames); a
// plain RTSP run; UDP MPEG-TS sent by ffmpeg; a source that never comes back (the stall
// exit, its gap unresumed). --no-reconnect's old behaviour: run_live_test.cpp.
#include <gtest/gtest.h>

#include <chrono>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <thread>

#include "tests/cli/live_run_checks.hpp"
#include "tests/support/cli_process.hpp"
#include "tests/support/device_fixture.hpp"
#include "tests/support/json_lines.hpp"
#include "tests/support/mjpeg_server.hpp"
#include "tests/support/stream_servers.hpp"

namespace longstream::testing {
namespace {

using namespace std::chrono_literals;

// Polls `done` every 20 ms until it holds, the process ended, or `timeout`.
bool wait_for(CliProcess& p, const std::function<bool()>& done, std::chrono::seconds timeout) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (!done()) {
    if (!p.running() || std::chrono::steady_clock::now() > end) return done();
    std::this_thread::sleep_for(20ms);
  }
  return true;
}

// A run of 10 frames whose server `stop()`s after 3 results and `restart()`s once the
// run says it is reconnecting: one sequence with one reported gap.
void expect_run_survives_a_restart(const std::string& dir, const std::string& url, const std::function<void()>& stop,
                                   const std::function<void()>& restart) {
  const std::string out = dir + "/out", results = dir + "/r.jsonl";
  CliProcess p("cli/longstream",
               run_args(url, out,
                        {"--max-frames", "10", "--results", results, "--gap-keyframe", "0.2",
                         // a restarted server on a loaded machine may take a while to answer
                         "--stall-timeout", "40"},
                        true),
               dir);
  ASSERT_TRUE(wait_for(p, [&] { return count_lines(results) >= 3; }, 120s)) << p.err();
  stop();
  ASSERT_TRUE(wait_for(p, [&] { return p.err().find("reconnecting (attempt ") != std::string::npos; }, 60s))
      << p.err();
  restart();
  ASSERT_EQ(p.wait(), 0) << p.err();
  expect_no_validation_messages(p.err());

  const auto summary = nlohmann::json::parse(read_text(out + "/summary.json"));
  EXPECT_EQ(summary["frames"], 10);
  EXPECT_EQ(summary["stop_reason"], "max frames");
  EXPECT_EQ(summary["settings"]["reconnect"], true);
  EXPECT_EQ(summary["reconnects"], 1) << summary.dump();
  ASSERT_EQ(summary["gaps"].size(), 1u) << summary.dump();
  const auto& gap = summary["gaps"][0];
  EXPECT_TRUE(gap["resumed"].get<bool>());
  EXPECT_GE(gap["attempts"].get<int>(), 1);
  EXPECT_FALSE(gap["cause"].get<std::string>().empty());
  EXPECT_GT(gap["start_time"].get<double>(), 1.6e9);
  const double duration = gap["duration_s"];
  EXPECT_GT(duration, 0.4);  // at least the first backoff
  EXPECT_DOUBLE_EQ(summary["time_without_input_s"].get<double>(), duration);

  // One sequence: every frame once, in order, and the one after the gap says so.
  const auto lines = read_json_lines(results);
  ASSERT_EQ(lines.size(), 10u);
  expect_lines_match_outputs(lines, out);
  size_t with_gap = 0;
  for (size_t i = 0; i < lines.size(); ++i) {
    if (!lines[i].contains("gap_before_s")) continue;
    ++with_gap;
    EXPECT_GE(i, 3u);
    EXPECT_DOUBLE_EQ(lines[i]["gap_before_s"].get<double>(), duration);
    EXPECT_TRUE(lines[i]["keyframe"].get<bool>()) << "frame " << i << ": a gap over --gap-keyframe";
  }
  EXPECT_EQ(with_gap, 1u);
  EXPECT_EQ(count_lines(out + "/poses/abs_pose.txt"), 11u);  // + header
}

TEST_F(DeviceTest, RunLiveReconnectsToAnMjpegServerRestartedOnTheSamePort) {
  const std::string dir = temp_dir("run_reconnect_mjpeg");
  auto server = std::make_unique<MjpegServer>(MjpegServerOptions{.fps = 30, .frames = 0});
  const int port = server->port();
  expect_run_survives_a_restart(
      dir, server->url(), [&] { server.reset(); },
      [&] { server = std::make_unique<MjpegServer>(MjpegServerOptions{.fps = 30, .frames = 0, .port = port}); });
  EXPECT_EQ(server->connections(), 1);
}

TEST_F(DeviceTest, RunLiveReconnectsToAnRtspServerRestartedOnTheSamePort) {
  const std::string dir = temp_dir("run_reconnect_rtsp");
  REQUIRE_STREAM_TOOL(missing_rtsp_server(dir));
  auto server = std::make_unique<RtspServer>(dir);
  const int port = server->port();
  expect_run_survives_a_restart(
      dir, server->url(), [&] { server->stop(); }, [&] { server = std::make_unique<RtspServer>(dir, port); });
}

// H.264 over RTP from GStreamer's RTSP server, no drop: a run as on any stream.
TEST_F(DeviceTest, RunLiveReadsAnRtspStream) {
  const std::string dir = temp_dir("run_live_rtsp");
  REQUIRE_STREAM_TOOL(missing_rtsp_server(dir));
  RtspServer server(dir);
  CliProcess p("cli/longstream", run_args(server.url(), dir + "/out", {"--max-frames", "5", "--results", dir + "/r.jsonl"}),
               dir);
  ASSERT_EQ(p.wait(), 0) << p.err();
  expect_no_validation_messages(p.err());
  const auto summary = nlohmann::json::parse(read_text(dir + "/out/summary.json"));
  EXPECT_EQ(summary["frames"], 5);
  EXPECT_EQ(summary["input"], "stream " + server.url());
  EXPECT_EQ(summary["reconnects"], 0);
  EXPECT_EQ(summary["gaps"].size(), 0u);
  const auto lines = read_json_lines(dir + "/r.jsonl");
  ASSERT_EQ(lines.size(), 5u);
  expect_lines_match_outputs(lines, dir + "/out");
}

// MPEG-TS over UDP, as ffmpeg sends it: `run` listens on the port.
TEST_F(DeviceTest, RunLiveReadsUdpMpegTsFromFfmpeg) {
  const std::string dir = temp_dir("run_live_udp");
  REQUIRE_STREAM_TOOL(missing_ffmpeg());
  UdpTsSender sender(dir, free_udp_port());
  CliProcess p("cli/longstream", run_args(sender.url(), dir + "/out", {"--max-frames", "5", "--results", dir + "/r.jsonl"}),
               dir);
  ASSERT_EQ(p.wait(), 0) << p.err() << "\nffmpeg: " << sender.err();
  expect_no_validation_messages(p.err());
  EXPECT_TRUE(sender.running()) << sender.err();
  const auto lines = read_json_lines(dir + "/r.jsonl");
  ASSERT_EQ(lines.size(), 5u);
  expect_lines_match_outputs(lines, dir + "/out");
}

// The server is gone for good: reopen attempts until --stall-timeout, then the stall exit
// with the outputs written and the gap in the summary, unresumed.
TEST_F(DeviceTest, RunLiveSourceThatNeverComesBackEndsInTheStall) {
  const std::string dir = temp_dir("run_reconnect_gone");
  auto server = std::make_unique<MjpegServer>(MjpegServerOptions{.fps = 30, .frames = 0});
  CliProcess p("cli/longstream",
               run_args(server->url(), dir + "/out", {"--results", dir + "/r.jsonl", "--stall-timeout", "2"}), dir);
  ASSERT_TRUE(wait_for(p, [&] { return count_lines(dir + "/r.jsonl") >= 2; }, 120s)) << p.err();
  server.reset();
  ASSERT_EQ(p.wait(), 3) << p.err();
  EXPECT_NE(p.err().find("no frame for 2 s, stopping (--stall-timeout; "), std::string::npos) << p.err();
  const auto summary = nlohmann::json::parse(read_text(dir + "/out/summary.json"));
  EXPECT_EQ(summary["stop_reason"], "stalled");
  EXPECT_EQ(summary["reconnects"], 0);
  ASSERT_EQ(summary["gaps"].size(), 1u);
  EXPECT_FALSE(summary["gaps"][0]["resumed"].get<bool>());
  EXPECT_GE(summary["gaps"][0]["attempts"].get<int>(), 1);
  EXPECT_GE(summary["time_without_input_s"].get<double>(), 1.9);
  EXPECT_EQ(summary["frames"].get<size_t>(), read_json_lines(dir + "/r.jsonl").size());
}

}  // namespace
}  // namespace longstream::testing
