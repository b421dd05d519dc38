#pragma once
// The one error every output writer reports, and the POSIX calls beneath the atomic
// whole files (atomic_file.hpp) and the line-appended files (append_file.hpp).
// A failed write names the file the user asked for and the cause:
//   "cannot write OUT/points/point_head/frame_000010.ply: No space left on device"
// `longstream` turns it into exit code 4 (docs/outputs.md).
#include <stdexcept>
#include <string>

namespace longstream::io {

class WriteFailed : public std::runtime_error {
 public:
  WriteFailed(const std::string& path, int error);            // cause: strerror(error)
  WriteFailed(const std::string& path, const std::string& cause);
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

// Writes all `size` bytes (retrying short writes and EINTR); 0, or the errno that stopped it.
int write_fully(int fd, const void* data, size_t size);

// fsync of the folder holding `path`, so a rename into it survives a power cut; errors are
// ignored (some file systems cannot sync folders, and the file itself is already synced).
void sync_parent_folder(const std::string& path);

}  // namespace longstream::io
