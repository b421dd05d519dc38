#include "io/formats/file_write.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>

namespace longstream::io {

WriteFailed::WriteFailed(const std::string& path, int error) : WriteFailed(path, std::string(std::strerror(error))) {}

WriteFailed::WriteFailed(const std::string& path, const std::string& cause)
    : std::runtime_error("cannot write " + path + ": " + cause), path_(path) {}

int write_fully(int fd, const void* data, size_t size) {
  const char* p = static_cast<const char*>(data);
  while (size > 0) {
    const ssize_t n = ::write(fd, p, size);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) return errno;
    if (n == 0) return EIO;
    p += n;
    size -= size_t(n);
  }
  return 0;
}

void sync_parent_folder(const std::string& path) {
  std::filesystem::path folder = std::filesystem::path(path).parent_path();
  if (folder.empty()) folder = ".";
  const int fd = ::open(folder.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return;
  (void)::fsync(fd);
  ::close(fd);
}

}  // namespace longstream::io
