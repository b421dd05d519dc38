#include "io/formats/results_stream.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <iostream>
#include <stdexcept>

#include "io/formats/file_write.hpp"
#include "io/formats/writer_state.hpp"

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
  open_target(path, O_TRUNC);
}

void ResultsStream::open_target(const std::string& path, int regular_flags) {
  path_ = path;
  if (path == "-") {
    fd_ = STDOUT_FILENO;
    owns_fd_ = false;
    return;
  }
  struct stat st {};
  const bool fifo = ::stat(path.c_str(), &st) == 0 && S_ISFIFO(st.st_mode);
  regular_ = !fifo;
  do {
    fd_ = ::open(path.c_str(), fifo ? O_WRONLY : (O_WRONLY | O_CREAT | regular_flags), 0644);
  } while (fd_ < 0 && errno == EINTR);
  if (fd_ < 0) throw std::runtime_error("cannot write --results " + path + ": " + std::strerror(errno));
  owns_fd_ = true;
}

void ResultsStream::write(const nlohmann::ordered_json& line) {
  if (fd_ < 0 || !error_.empty()) return;
  const std::string text = line.dump() + "\n";
  const int error = write_fully(fd_, text.data(), text.size());
  if (error) {
    // A file keeps whole lines only: back to the end of the last one.
    if (regular_) (void)!::ftruncate(fd_, off_t(length_));
    error_ = std::string(error == EPIPE ? "the reader closed it" : std::strerror(error));
    std::cerr << "longstream run: --results " << (path_ == "-" ? "(standard output)" : path_) << ": " << error_
              << "; no more result lines (the run goes on)\n";
    return;
  }
  length_ += text.size();
  ++lines_;
}

void ResultsStream::save(std::ostream& state) const {
  StateOut out(state);
  out.tag("RSLT");
  out.put<uint64_t>(lines_);
  out.put<uint64_t>(length_);
  out.str(error_);
}

void ResultsStream::restore(const std::string& path, std::istream& state) {
  StateIn in(state);
  in.tag("RSLT");
  lines_ = in.get<uint64_t>();
  length_ = in.get<uint64_t>();
  error_ = in.str();
  open_target(path, 0);
  if (!regular_) return;  // standard output or a FIFO: the lines go on from here
  struct stat st {};
  if (::fstat(fd_, &st) != 0 || uint64_t(st.st_size) < length_)
    throw std::runtime_error("--results " + path + " is shorter than the checkpoint recorded");
  if (::ftruncate(fd_, off_t(length_)) != 0 || ::lseek(fd_, off_t(length_), SEEK_SET) < 0)
    throw std::runtime_error("cannot write --results " + path + ": " + std::strerror(errno));
}

void ResultsStream::close() {
  if (owns_fd_ && fd_ >= 0) ::close(fd_);
  fd_ = -1;
  owns_fd_ = false;
}

}  // namespace longstream::io
