#pragma once
// poses/frame_times.txt: when each frame was captured and how long it took to its result,
// one line per frame, appended and flushed as frames finish (so it survives any stop):
//   # frame source_frame timestamp capture_time latency_ms
//   0 46 0 1765830000.150235 5348.658
// frame: processed index; source_frame: the frame's number in the source; timestamp: source
// timestamp (s); capture_time: seconds since 1970; latency_ms: capture to result.
#include <cstdint>
#include <cstdio>
#include <string>

namespace longstream::io {

class FrameTimesFile {
 public:
  FrameTimesFile() = default;
  ~FrameTimesFile();
  FrameTimesFile(const FrameTimesFile&) = delete;
  FrameTimesFile& operator=(const FrameTimesFile&) = delete;

  void open(const std::string& path);  // creates / truncates; throws std::runtime_error
  void add(int64_t frame, size_t source_frame, double timestamp, double capture_time, double latency_ms);
  void close();

 private:
  std::string path_;
  std::FILE* file_ = nullptr;
};

}  // namespace longstream::io
