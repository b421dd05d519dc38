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
#include <functional>
#include <memory>
#include <string>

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
};

// A camera (/dev/video*, or all digits: a camera index) or a URL whose scheme names a
// stream (rtsp, rtsps, rtmp, http, https, udp, tcp, rtp, srt).
bool is_live_input(const std::string& input);

// Opens the source (a FrameSourceError naming it when it cannot be opened) and starts its
// capture thread.
std::unique_ptr<FrameSource> open_live_source(const std::string& input, const LiveSourceOptions& options);

// Why a live source's next() returned nullopt ("the stream ended", a read error, ...);
// empty for other sources and while it has not ended.
std::string end_reason(const FrameSource& source);

}  // namespace longstream::io
