#include "io/formats/frame_times_file.hpp"

#include <cerrno>
#include <cstring>
#include <stdexcept>

namespace longstream::io {

FrameTimesFile::~FrameTimesFile() {
  if (file_) std::fclose(file_);
}

void FrameTimesFile::open(const std::string& path) {
  path_ = path;
  file_ = std::fopen(path.c_str(), "w");
  if (!file_) throw std::runtime_error("cannot write " + path + ": " + std::strerror(errno));
  std::fputs("# frame source_frame timestamp capture_time latency_ms\n", file_);
}

void FrameTimesFile::add(int64_t frame, size_t source_frame, double timestamp, double capture_time,
                         double latency_ms) {
  if (!file_) throw std::logic_error("FrameTimesFile::add before open");
  std::fprintf(file_, "%lld %zu %.9g %.6f %.3f\n", static_cast<long long>(frame), source_frame, timestamp,
               capture_time, latency_ms);
  if (std::fflush(file_) != 0 || std::ferror(file_)) throw std::runtime_error("write failed: " + path_);
}

void FrameTimesFile::close() {
  if (!file_) return;
  const bool ok = std::fclose(file_) == 0;
  file_ = nullptr;
  if (!ok) throw std::runtime_error("write failed: " + path_);
}

}  // namespace longstream::io
