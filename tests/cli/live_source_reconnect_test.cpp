// The live source's reconnecting (no engine): a server that closes every connection after
// a few frames is reopened each time and the frames go on numbered as one stream, each gap
// recorded and carried by the first frame after it; a server that is gone ends in the
// stall, its gap unresumed; the backoff doubles to its cap.
#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "io/sources/live_source.hpp"
#include "tests/support/mjpeg_server.hpp"

namespace longstream::testing {
namespace {

using namespace std::chrono_literals;

io::LiveSourceOptions reconnecting() {
  io::LiveSourceOptions o;
  o.size = 70;
  o.drop = false;
  o.stall_timeout_s = 10;
  o.reconnect = true;
  o.backoff_first_s = 0.05;  // short waits: the test is about what happens, not the timing
  o.backoff_max_s = 0.2;
  return o;
}

TEST(LiveSourceReconnect, BackoffDoublesToItsMaximum) {
  io::LiveSourceOptions o;  // the defaults: 0.5 s doubling to 8 s
  std::vector<double> waits;
  for (size_t attempt = 1; attempt <= 7; ++attempt) waits.push_back(io::reconnect_backoff_s(attempt, o));
  EXPECT_EQ(waits, (std::vector<double>{0.5, 1, 2, 4, 8, 8, 8}));
}

// Every connection gives 4 frames and then ends: 10 frames need two reconnects.
TEST(LiveSourceReconnect, AStreamThatEndsIsReopenedAndItsFramesGoOn) {
  MjpegServer server({.fps = 100, .frames = 4});
  auto source = io::open_live_source(server.url(), reconnecting());
  std::vector<size_t> attempts;
  io::on_reconnect_attempt(*source, [&](size_t attempt) { attempts.push_back(attempt); });
  for (size_t i = 0; i < 10; ++i) {
    auto f = source->next();
    ASSERT_TRUE(f) << "frame " << i;
    EXPECT_EQ(f->index, i);
    EXPECT_EQ(f->source_index, i);  // captured frames are numbered across connections
    EXPECT_EQ(f->name, "frame_00000" + std::to_string(i));
    EXPECT_EQ(f->gap_before_s.has_value(), i == 4 || i == 8) << "frame " << i;
    EXPECT_GT(f->gap_before_s.value_or(1), 0.04);  // at least the first backoff
  }
  EXPECT_GE(server.connections(), 3);
  const auto gaps = io::source_gaps(*source);
  ASSERT_GE(gaps.size(), 2u);
  for (size_t g = 0; g < 2; ++g) {
    EXPECT_EQ(gaps[g].cause, "the stream ended");
    EXPECT_TRUE(gaps[g].resumed);
    EXPECT_GE(gaps[g].attempts, 1u);
    EXPECT_GT(gaps[g].start_unix_s, 1.6e9);
  }
  EXPECT_FALSE(attempts.empty());
  EXPECT_TRUE(io::end_reason(*source).empty());  // it never ended
}

// A server that is gone for good: reopen attempts until --stall-timeout, then the stall,
// the one gap unresumed and its attempts counted.
TEST(LiveSourceReconnect, ASourceThatNeverComesBackStalls) {
  auto o = reconnecting();
  o.stall_timeout_s = 1;
  std::unique_ptr<io::FrameSource> source;
  {
    MjpegServer server({.fps = 100, .frames = 0});
    source = io::open_live_source(server.url(), o);
    ASSERT_TRUE(source->next());
  }  // the server stops: the connection closes, nobody listens
  const auto start = std::chrono::steady_clock::now();
  try {
    while (source->next()) {
    }
    FAIL() << "no stall reported";
  } catch (const io::LiveSourceStalled& e) {
    EXPECT_NE(std::string(e.what()).find("no frame for 1 s, stopping (--stall-timeout; "), std::string::npos)
        << e.what();
    EXPECT_NE(std::string(e.what()).find(" reconnect attempts)"), std::string::npos) << e.what();
  }
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 5.0);
  const auto gaps = io::source_gaps(*source);
  ASSERT_EQ(gaps.size(), 1u);
  EXPECT_FALSE(gaps[0].resumed);
  EXPECT_GE(gaps[0].attempts, 2u);
  EXPECT_GE(gaps[0].duration_s, 0.9);
}

// The server goes silent with the connection open: after reconnect_after_s the source
// counts it as a drop and reopens (the server's next connection starts a fresh stream).
TEST(LiveSourceReconnect, ASilentStreamIsADropAfterReconnectAfter) {
  MjpegServer server({.fps = 100, .frames = 3, .stall_at_end = true});
  auto o = reconnecting();
  o.reconnect_after_s = 0.5;
  auto source = io::open_live_source(server.url(), o);
  // The stalled connection is held by the server's one-client loop until it is dropped
  // (the reopen waits in the listen queue): the fourth frame comes from connection 2.
  for (size_t i = 0; i < 4; ++i) ASSERT_TRUE(source->next()) << "frame " << i;
  const auto gaps = io::source_gaps(*source);
  ASSERT_GE(gaps.size(), 1u);
  EXPECT_EQ(gaps[0].cause, "no frame for 0.5 s");
  EXPECT_TRUE(gaps[0].resumed);
}

}  // namespace
}  // namespace longstream::testing
