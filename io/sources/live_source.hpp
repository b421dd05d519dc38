#pragma once
// Live inputs of `longstream run`: a camera (/dev/videoN or a camera index, through
// OpenCV's V4L2 back end) or a network stream (rtsp://, http(s):// MJPEG or HLS, udp://,
// tcp://, ... through its FFmpeg back end).
//
//   LiveSourceOptions o;  o.drop = true;  o.stall_timeout_s = 10;
//   auto source = open_live_source("http://127.0.0.1:8080/stream.mjpg", o);
//   while (auto frame = source->next()) use(*frame);   // nullopt: the stream ended
//
// A capture thread reads the source as fast as it delivers. With `drop` it keeps only
// the newest frame, so the engine always takes the newest and latency never builds up
// (frames replaced before the engine took them are counted as dropped); without it every
// frame is queued and the capture waits while the queue is full. Preprocessing happens in
// next(), only for the frames processed.
//
// next() returns nullopt when the stream ends (or breaks: end_reason() says which, and
// the run ends cleanly) and when options.stop_requested() says so; it throws
// LiveSourceStalled when no frame came for stall_timeout_s.
//
// With `reconnect` the capture thread instead reopens a stream that ended, broke or was
// silent for reconnect_after_s, waiting reconnect_backoff_s() before each attempt, until
// a frame comes again (the session goes on: indices continue, the first frame after the
// gap carries Frame::gap_before_s, source_gaps() lists the gaps) or until stall_timeout_s
// of silence in all (LiveSourceStalled, as without reconnecting).
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "io/sources/frame_source.hpp"

namespace longstream::io {

class LiveSourceStalled : public FrameSourceError {
 public:
  using FrameSourceError::FrameSourceError;
};

struct LiveSourceOptions {
  int size = preprocess::kDefaultLongSide;  // long side before the snap to multiples of 14
  size_t stride = 1;                        // keep every stride-th captured frame
  size_t max_frames = 0;                    // 0: no limit (frames handed out)
  bool drop = true;                         // keep only the newest frame (else queue all)
  double stall_timeout_s = 10;              // no frame for this long: LiveSourceStalled; 0 = wait forever
  size_t queue_frames = 64;                 // drop == false: frames queued before the capture waits
  // Polled while next() waits: true ends the wait with nullopt (the CLI passes its signal flag).
  std::function<bool()> stop_requested;
  bool reconnect = false;                   // reopen a stream that stopped (run: on unless --no-reconnect)
  double reconnect_after_s = 2;             // reconnect: this long without a frame is a drop
  double backoff_first_s = 0.5;             // reconnect: the wait before the first reopen attempt,
  double backoff_max_s = 8;                 //   doubling up to this
};

// One time a reconnecting live source stopped delivering.
struct SourceGap {
  double start_unix_s = 0;  // when the last frame before it arrived, seconds since 1970
  double duration_s = 0;    // until the first frame after it (resumed), else until now
  std::string cause;        // "the stream ended", "read error (...)", "no frame for 2 s"
  size_t attempts = 0;      // reopen attempts made
  bool resumed = false;     // false: the source never came back (the run stalled or stopped in it)
};

// The wait before reopen attempt `attempt` (1, 2, ...): backoff_first_s doubled per
// earlier attempt, at most backoff_max_s.
double reconnect_backoff_s(size_t attempt, const LiveSourceOptions& options);

// A camera (/dev/video*, or all digits: a camera index) or a URL whose scheme names a
// stream (rtsp, rtsps, rtmp, http, https, udp, tcp, rtp, srt).
bool is_live_input(const std::string& input);

// Opens the source (a FrameSourceError naming it when it cannot be opened) and starts its
// capture thread.
std::unique_ptr<FrameSource> open_live_source(const std::string& input, const LiveSourceOptions& options);

// Why a live source's next() returned nullopt ("the stream ended", a read error, ...);
// empty for other sources and while it has not ended.
std::string end_reason(const FrameSource& source);

// A reconnecting live source's gaps so far, oldest first (empty for other sources).
std::vector<SourceGap> source_gaps(const FrameSource& source);

// While next() waits for a reconnect, `callback(attempt)` is called (on the caller's
// thread) each time a new reopen attempt starts. No-op for other sources.
void on_reconnect_attempt(FrameSource& source, std::function<void(size_t attempt)> callback);

}  // namespace longstream::io
