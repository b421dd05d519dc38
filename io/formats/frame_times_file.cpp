#include "io/formats/frame_times_file.hpp"

#include <cstdio>
#include <stdexcept>

#include "io/formats/writer_state.hpp"

namespace longstream::io {

void FrameTimesFile::open(const std::string& path) {
  file_.open(path);
  file_.append("# frame source_frame timestamp capture_time latency_ms\n");
}

void FrameTimesFile::add(int64_t frame, size_t source_frame, double timestamp, double capture_time,
                         double latency_ms) {
  if (!file_.is_open()) throw std::logic_error("FrameTimesFile::add before open");
  char line[1024];  // %.6f of any double fits
  const int n = std::snprintf(line, sizeof line, "%lld %zu %.9g %.6f %.3f\n", static_cast<long long>(frame),
                              source_frame, timestamp, capture_time, latency_ms);
  if (n < 0 || size_t(n) >= sizeof line) throw std::logic_error("FrameTimesFile: line too long");
  file_.append(std::string_view(line, size_t(n)));
}

void FrameTimesFile::close() { file_.close(); }

void FrameTimesFile::save(std::ostream& state) const {
  StateOut out(state);
  out.tag("TIME");
  out.put<uint64_t>(file_.size());
}

void FrameTimesFile::restore(const std::string& path, std::istream& state) {
  StateIn in(state);
  in.tag("TIME");
  file_.reopen(path, in.get<uint64_t>());
}

}  // namespace longstream::io
