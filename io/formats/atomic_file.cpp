#include "io/formats/atomic_file.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <streambuf>

#include "io/formats/file_write.hpp"

namespace longstream::io {

namespace {
constexpr size_t kBufferSize = 1 << 16;
}

// Hands everything an ostream writes to its AtomicFile (which buffers it).
class AtomicFileBuffer : public std::streambuf {
 public:
  explicit AtomicFileBuffer(AtomicFile& file) : file_(file) {}

 protected:
  std::streamsize xsputn(const char* s, std::streamsize n) override {
    return file_.put(s, size_t(n)) ? n : 0;
  }
  int_type overflow(int_type c) override {
    if (traits_type::eq_int_type(c, traits_type::eof())) return traits_type::not_eof(c);
    const char ch = traits_type::to_char_type(c);
    return file_.put(&ch, 1) ? c : traits_type::eof();
  }

 private:
  AtomicFile& file_;
};

AtomicFile::AtomicFile(std::string path) : path_(std::move(path)), partial_(partial_path(path_)) {
  do {
    fd_ = ::open(partial_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
  } while (fd_ < 0 && errno == EINTR);
  if (fd_ < 0) throw WriteFailed(path_, errno);
  buffer_.reserve(kBufferSize);
}

AtomicFile::~AtomicFile() {
  if (fd_ >= 0) {
    ::close(fd_);
    ::unlink(partial_.c_str());
  }
}

bool AtomicFile::flush_buffer() {
  if (error_) return false;
  if (!buffer_.empty()) error_ = write_fully(fd_, buffer_.data(), buffer_.size());
  buffer_.clear();
  return error_ == 0;
}

bool AtomicFile::put(const char* data, size_t size) {
  if (error_ || fd_ < 0) return false;
  if (buffer_.size() + size > kBufferSize && !flush_buffer()) return false;
  if (size >= kBufferSize) {
    error_ = write_fully(fd_, data, size);
    return error_ == 0;
  }
  buffer_.insert(buffer_.end(), data, data + size);
  return true;
}

void AtomicFile::check() const {
  if (error_) throw WriteFailed(path_, error_);
}

void AtomicFile::write(const void* data, size_t size) {
  if (fd_ < 0) throw std::logic_error("AtomicFile::write after commit: " + path_);
  put(static_cast<const char*>(data), size);
  check();
}

std::ostream& AtomicFile::stream() {
  if (!stream_) {
    streambuf_ = std::make_unique<AtomicFileBuffer>(*this);
    stream_ = std::make_unique<std::ostream>(streambuf_.get());
  }
  return *stream_;
}

void AtomicFile::commit() {
  if (fd_ < 0) throw std::logic_error("AtomicFile::commit twice: " + path_);
  if (stream_ && !*stream_ && !error_) error_ = EIO;  // a formatting failure the buffer did not see
  flush_buffer();
  if (!error_ && ::fsync(fd_) != 0) error_ = errno;
  const int fd = fd_;
  fd_ = -1;
  if (::close(fd) != 0 && !error_) error_ = errno;
  if (!error_ && std::rename(partial_.c_str(), path_.c_str()) != 0) error_ = errno;
  if (error_) {
    ::unlink(partial_.c_str());
    check();
  }
  sync_parent_folder(path_);
}

void write_file_atomically(const std::string& path, std::string_view bytes) {
  AtomicFile f(path);
  f.write(bytes);
  f.commit();
}

void remove_partial_files(const std::string& folder, const std::vector<std::string>& keep) {
  namespace fs = std::filesystem;
  std::error_code ec;
  auto kept = [&](const fs::path& p) {
    for (const auto& k : keep)
      if (fs::equivalent(p, k, ec)) return true;
    return false;
  };
  std::vector<fs::path> partial;
  for (auto it = fs::recursive_directory_iterator(folder, ec); !ec && it != fs::recursive_directory_iterator();
       it.increment(ec))
    if (it->is_regular_file(ec) && it->path().filename().string().find(".partial") != std::string::npos &&
        !kept(it->path()))
      partial.push_back(it->path());
  for (const auto& p : partial) fs::remove(p, ec);
}

}  // namespace longstream::io
