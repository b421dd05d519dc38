// The live source against a local MJPEG-over-HTTP server (no camera, no network, no
// engine): newest-frame capture with counted drops, --no-drop's complete queue, the end of
// a stream, a stall, and sources that cannot be opened.
#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "io/sources/live_source.hpp"
#include "tests/support/mjpeg_server.hpp"

namespace longstream::testing {
namespace {

using namespace std::chrono_literals;

io::LiveSourceOptions options(bool drop) {
  io::LiveSourceOptions o;
  o.size = 70;  // the server's 70 x 56 frames stay unresampled
  o.drop = drop;
  o.stall_timeout_s = 5;
  return o;
}

// Mean |RGB difference| between a frame and a BGR image of its size.
double mean_abs_diff(const io::Frame& f, const cv::Mat& bgr) {
  double sum = 0;
  for (int y = 0; y < bgr.rows; ++y)
    for (int x = 0; x < bgr.cols; ++x)
      for (int c = 0; c < 3; ++c)
        sum += std::abs(double(f.rgb.pixels[size_t(3 * (y * bgr.cols + x) + c)]) - double(bgr.at<cv::Vec3b>(y, x)[2 - c]));
  return sum / double(bgr.total() * 3);
}

TEST(LiveSource, TellsLiveInputsFromFiles) {
  for (const char* s : {"/dev/video0", "/dev/video12", "3", "rtsp://cam/1", "RTSP://cam/1", "http://h/x.mjpg",
                        "https://h/live.m3u8", "udp://0.0.0.0:5000", "tcp://127.0.0.1:9000"})
    EXPECT_TRUE(io::is_live_input(s)) << s;
  for (const char* s : {"video.mp4", "frames/", "file:///tmp/a.mp4", "ftp://h/x", "://x", "12345", ""})
    EXPECT_FALSE(io::is_live_input(s)) << s;
}

// The engine side is slower than the stream: it only ever gets the newest frame, the
// frames it never saw are counted, and the numbers add up.
TEST(LiveSource, KeepsOnlyTheNewestFrameAndCountsTheDrops) {
  MjpegServer server({.fps = 200, .frames = 0});
  auto source = io::open_live_source(server.url(), options(true));
  std::vector<size_t> numbers;
  for (int i = 0; i < 6; ++i) {
    auto f = source->next();
    ASSERT_TRUE(f);
    EXPECT_EQ(f->index, size_t(i));
    EXPECT_EQ(f->rgb.width, 70);
    EXPECT_EQ(f->rgb.height, 56);
    EXPECT_EQ(f->chw.size(), size_t(3 * 70 * 56));
    EXPECT_GT(f->capture_unix_s, 1.6e9);
    numbers.push_back(f->source_index);
    std::this_thread::sleep_for(60ms);  // "inference"
  }
  for (size_t i = 1; i < numbers.size(); ++i) EXPECT_GT(numbers[i], numbers[i - 1] + 1) << "frames were skipped";
  const auto stats = source->capture_stats();
  ASSERT_TRUE(stats);
  EXPECT_GT(stats->dropped, 20u);
  // Every captured frame was handed out, dropped, or is the one waiting now (at most one).
  EXPECT_GE(stats->captured, stats->dropped + 6);
  EXPECT_LE(stats->captured, stats->dropped + 6 + 1);
  EXPECT_TRUE(source->is_live());
}

// The frame that sized the session is replaced by a newer one after the session's start.
TEST(LiveSource, TakeNewerReplacesAStaleFrame) {
  MjpegServer server({.fps = 200, .frames = 0});
  auto source = io::open_live_source(server.url(), options(true));
  auto f = source->next();
  ASSERT_TRUE(f);
  const size_t first = f->source_index;
  const size_t dropped = source->capture_stats()->dropped;
  std::this_thread::sleep_for(100ms);  // "session start"
  source->take_newer(*f);
  EXPECT_EQ(f->index, 0u);
  EXPECT_GT(f->source_index, first);
  EXPECT_DOUBLE_EQ(f->timestamp, 0.0);
  EXPECT_GE(source->capture_stats()->dropped, dropped + 1);
  auto g = source->next();
  ASSERT_TRUE(g);
  EXPECT_EQ(g->index, 1u);
  EXPECT_GT(g->source_index, f->source_index);
  // Without dropping nothing is replaced.
  MjpegServer server2({.fps = 200, .frames = 5});
  auto queued = io::open_live_source(server2.url(), options(false));
  auto h = queued->next();
  ASSERT_TRUE(h);
  std::this_thread::sleep_for(100ms);
  queued->take_newer(*h);
  EXPECT_EQ(h->source_index, 0u);
}

// --no-drop: every frame, in order, then the end of the stream (not an error).
TEST(LiveSource, NoDropHandsOutEveryFrameThenEnds) {
  MjpegServer server({.fps = 200, .frames = 12});
  auto source = io::open_live_source(server.url(), options(false));
  size_t n = 0;
  while (auto f = source->next()) {
    EXPECT_EQ(f->source_index, n);
    // The pixels are the server's frame n (JPEG: close to it, and closer than to frame n + 1).
    EXPECT_LT(mean_abs_diff(*f, MjpegServer::pattern(n, 70, 56)), 8) << "frame " << n;
    EXPECT_LT(mean_abs_diff(*f, MjpegServer::pattern(n, 70, 56)), mean_abs_diff(*f, MjpegServer::pattern(n + 1, 70, 56)));
    ++n;
    std::this_thread::sleep_for(20ms);
  }
  EXPECT_EQ(n, 12u);
  EXPECT_EQ(source->capture_stats()->dropped, 0u);
  EXPECT_EQ(source->capture_stats()->captured, 12u);
  EXPECT_EQ(io::end_reason(*source), "the stream ended");
}

TEST(LiveSource, MaxFramesAndStride) {
  MjpegServer server({.fps = 200, .frames = 20});
  auto o = options(false);
  o.stride = 3;
  o.max_frames = 4;
  auto source = io::open_live_source(server.url(), o);
  std::vector<size_t> numbers;
  while (auto f = source->next()) numbers.push_back(f->source_index);
  EXPECT_EQ(numbers, (std::vector<size_t>{0, 3, 6, 9}));
}

// A stream that goes silent: LiveSourceStalled after the timeout, naming the source.
TEST(LiveSource, AStalledStreamTimesOut) {
  MjpegServer server({.fps = 100, .frames = 3, .stall_at_end = true});
  auto o = options(false);
  o.stall_timeout_s = 0.8;
  auto source = io::open_live_source(server.url(), o);
  for (int i = 0; i < 3; ++i) ASSERT_TRUE(source->next());
  const auto start = std::chrono::steady_clock::now();
  try {
    source->next();
    FAIL() << "no stall reported";
  } catch (const io::LiveSourceStalled& e) {
    EXPECT_NE(std::string(e.what()).find(server.url()), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("no frame for 0.8 s"), std::string::npos) << e.what();
  }
  const double waited = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_LT(waited, 3.0);
}

// A connection cut in the middle of a frame ends the stream; what came before is kept.
TEST(LiveSource, ASourceThatDiesEndsTheStream) {
  MjpegServer server({.fps = 100, .frames = 5, .cut_mid_frame = true});
  auto source = io::open_live_source(server.url(), options(false));
  size_t n = 0;
  while (auto f = source->next()) ++n;
  EXPECT_GE(n, 5u);  // FFmpeg may still decode the half frame
  EXPECT_LE(n, 6u);
  EXPECT_FALSE(io::end_reason(*source).empty());
}

TEST(LiveSource, ASourceThatCannotBeOpenedIsOneErrorNamingIt) {
  // A port nobody listens on: bind one, note it, close it.
  std::string url;
  {
    MjpegServer closed({});
    url = closed.url();
  }
  try {
    io::open_live_source(url, options(true));
    FAIL();
  } catch (const io::FrameSourceError& e) {
    EXPECT_EQ(std::string(e.what()).rfind(url + ": cannot open stream", 0), 0u) << e.what();
  }
  try {
    io::open_live_source("/dev/video99", options(true));
    FAIL();
  } catch (const io::FrameSourceError& e) {
    EXPECT_EQ(std::string(e.what()), "/dev/video99: no such camera device");
  }
}

}  // namespace
}  // namespace longstream::testing
