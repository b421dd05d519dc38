#include "io/formats/results_stream.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <iostream>
#include <stdexcept>

namespace longstream::io {

ResultsStream::~ResultsStream() { close(); }

void ResultsStream::check_target(const std::string& path, bool overwrite) {
  if (path.empty()) throw std::runtime_error("--results needs '-' or a file name");
  if (path == "-") return;
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return;  // created by open()
  if (S_ISFIFO(st.st_mode)) return;
  if (S_ISDIR(st.st_mode)) throw std::runtime_error("--results " + path + " is a folder");
  if (!S_ISREG(st.st_mode)) throw std::runtime_error("--results " + path + " is neither a file nor a FIFO");
  if (!overwrite) throw std::runtime_error("--results " + path + " exists (use --overwrite to replace it)");
}

void ResultsStream::open(const std::string& path, bool overwrite) {
  check_target(path, overwrite);
  path_ = path;
  if (path == "-") {
    fd_ = STDOUT_FILENO;
    owns_fd_ = false;
    return;
  }
  struct stat st {};
  const bool fifo = ::stat(path.c_str(), &st) == 0 && S_ISFIFO(st.st_mode);
  do {
    fd_ = ::open(path.c_str(), fifo ? O_WRONLY : (O_WRONLY | O_CREAT | O_TRUNC), 0644);
  } while (fd_ < 0 && errno == EINTR);
  if (fd_ < 0) throw std::runtime_error("cannot write --results " + path + ": " + std::strerror(errno));
  owns_fd_ = true;
}

void ResultsStream::write(const nlohmann::ordered_json& line) {
  if (fd_ < 0 || !error_.empty()) return;
  const std::string text = line.dump() + "\n";
  size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = ::write(fd_, text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      error_ = std::string(errno == EPIPE ? "the reader closed it" : std::strerror(errno));
      std::cerr << "longstream run: --results " << (path_ == "-" ? "(standard output)" : path_) << ": " << error_
                << "; no more result lines (the run goes on)\n";
      return;
    }
    done += size_t(n);
  }
  ++lines_;
}

void ResultsStream::close() {
  if (owns_fd_ && fd_ >= 0) ::close(fd_);
  fd_ = -1;
  owns_fd_ = false;
}

}  // namespace longstream::io
