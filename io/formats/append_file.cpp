#include "io/formats/append_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <stdexcept>

#include "io/formats/file_write.hpp"

namespace longstream::io {

AppendFile::~AppendFile() {
  if (fd_ >= 0) ::close(fd_);
}

void AppendFile::open_fd(const std::string& path, int flags) {
  close();
  path_ = path;
  do {
    fd_ = ::open(path.c_str(), O_WRONLY | O_CLOEXEC | flags, 0666);
  } while (fd_ < 0 && errno == EINTR);
  if (fd_ < 0) throw WriteFailed(path, errno);
}

void AppendFile::open(const std::string& path) {
  open_fd(path, O_CREAT | O_TRUNC);
  size_ = 0;
}

void AppendFile::reopen(const std::string& path, uint64_t length) {
  open_fd(path, 0);
  struct stat st {};
  if (::fstat(fd_, &st) != 0) throw WriteFailed(path, errno);
  if (uint64_t(st.st_size) < length)
    throw std::runtime_error(path + " holds " + std::to_string(st.st_size) + " bytes, fewer than the " +
                             std::to_string(length) + " the checkpoint recorded");
  if (::ftruncate(fd_, off_t(length)) != 0 || ::lseek(fd_, off_t(length), SEEK_SET) < 0) throw WriteFailed(path, errno);
  size_ = length;
}

void AppendFile::append(std::string_view lines) {
  if (fd_ < 0) throw std::logic_error("AppendFile::append before open");
  if (lines.empty()) return;
  if (lines.back() != '\n') throw std::logic_error("AppendFile::append of a partial line: " + path_);
  const int error = write_fully(fd_, lines.data(), lines.size());
  if (error) {
    // Part of it may be out: back to the last whole line.
    (void)!::ftruncate(fd_, off_t(size_));
    (void)::lseek(fd_, off_t(size_), SEEK_SET);
    throw WriteFailed(path_, error);
  }
  size_ += lines.size();
}

void AppendFile::close() {
  if (fd_ < 0) return;
  const int fd = fd_;
  fd_ = -1;
  if (::close(fd) != 0) throw WriteFailed(path_, errno);
}

}  // namespace longstream::io
