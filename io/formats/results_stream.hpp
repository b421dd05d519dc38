#pragma once
// `longstream run --results -|FILE|FIFO`: one JSON object per line, written and flushed
// the moment each frame is done, so a consumer can follow the run live.
//
//   ResultsStream::check_target(path, overwrite);   // before any device work
//   ResultsStream results;  results.open(path, overwrite);
//   results.write(result_line(...));
//
// "-" is standard output. An existing FIFO is written into (open waits for its reader);
// an existing regular file is refused unless `overwrite`. A failed write (the reader went
// away: EPIPE, or a full disk) stops the stream with one message on stderr and the run
// carries on; ok() then says false and error() why. Each line goes out in one write(2);
// in a regular file a line that fails half-way is cut off again, so the file ends on a
// full line. save()/restore() are its checkpoint (lines, byte length, error): restore()
// instead of open() cuts a regular file back to that length and appends from there.
#include <cstdint>
#include <istream>
#include <ostream>
#include <string>

#include <nlohmann/json.hpp>

namespace longstream::io {

class ResultsStream {
 public:
  ResultsStream() = default;
  ~ResultsStream();
  ResultsStream(const ResultsStream&) = delete;
  ResultsStream& operator=(const ResultsStream&) = delete;

  // Throws std::runtime_error when `path` cannot be a results target.
  static void check_target(const std::string& path, bool overwrite);
  void open(const std::string& path, bool overwrite);
  bool is_open() const { return fd_ >= 0; }
  void write(const nlohmann::ordered_json& line);
  void close();
  bool ok() const { return error_.empty(); }
  const std::string& error() const { return error_; }
  size_t lines() const { return lines_; }

  void save(std::ostream& state) const;
  void restore(const std::string& path, std::istream& state);

 private:
  void open_target(const std::string& path, int regular_flags);
  std::string path_;
  int fd_ = -1;
  bool owns_fd_ = false;
  bool regular_ = false;  // a regular file (not standard output, not a FIFO)
  uint64_t length_ = 0;   // bytes of whole lines written
  size_t lines_ = 0;
  std::string error_;
};

}  // namespace longstream::io
