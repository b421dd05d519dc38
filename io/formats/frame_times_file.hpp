#pragma once
// poses/frame_times.txt: when each frame was captured and how long it took to its result,
// one line per frame, each written in one write(2) as frames finish (append_file.hpp: the
// file survives any stop and ends on a full line):
//   # frame source_frame timestamp capture_time latency_ms
//   0 46 0 1765830000.150235 5348.658
// frame: processed index; source_frame: the frame's number in the source; timestamp: source
// timestamp (s); capture_time: seconds since 1970; latency_ms: capture to result.
#include <cstdint>
#include <istream>
#include <ostream>
#include <string>

#include "io/formats/append_file.hpp"

namespace longstream::io {

class FrameTimesFile {
 public:
  void open(const std::string& path);  // creates / truncates; throws WriteFailed
  void add(int64_t frame, size_t source_frame, double timestamp, double capture_time, double latency_ms);
  void close();

  // The file's length (a checkpoint); restore() instead of open() cuts it back to that
  // length and appends from there.
  void save(std::ostream& state) const;
  void restore(const std::string& path, std::istream& state);

 private:
  AppendFile file_;
};

}  // namespace longstream::io
