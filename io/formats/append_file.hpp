#pragma once
// A text file that grows line by line (poses/*.txt, frame_times.txt): each append goes out
// in one write(2), so a kill leaves whole lines only, and a write that fails (a full disk)
// is cut back to the last whole line before WriteFailed is thrown: the file always ends on
// a full line. size() is the byte length, which a checkpoint records; reopen() cuts the
// file back to such a length and appends from there (the lines after it are written again).
#include <cstdint>
#include <string>
#include <string_view>

namespace longstream::io {

class AppendFile {
 public:
  AppendFile() = default;
  ~AppendFile();
  AppendFile(const AppendFile&) = delete;
  AppendFile& operator=(const AppendFile&) = delete;

  void open(const std::string& path);                     // creates / truncates
  void reopen(const std::string& path, uint64_t length);  // must hold at least `length` bytes
  void append(std::string_view lines);                    // whole lines, ending in '\n'
  void close();
  bool is_open() const { return fd_ >= 0; }
  uint64_t size() const { return size_; }
  const std::string& path() const { return path_; }

 private:
  void open_fd(const std::string& path, int flags);
  std::string path_;
  int fd_ = -1;
  uint64_t size_ = 0;
};

}  // namespace longstream::io
