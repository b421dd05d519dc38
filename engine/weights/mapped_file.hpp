#pragma once
// A read-only memory map of a whole file. Both the safetensors reader and the
// PyTorch checkpoint reader validate offsets against size() before touching data(),
// so a truncated or hostile file can never make them read past its end.
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>

namespace longstream::weights {

class MappedFileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class MappedFile {
 public:
  MappedFile() = default;
  // Throws MappedFileError ("<path>: <reason>") if the file cannot be opened or mapped.
  explicit MappedFile(const std::string& path);
  MappedFile(MappedFile&& other) noexcept;
  MappedFile& operator=(MappedFile&& other) noexcept;
  MappedFile(const MappedFile&) = delete;
  MappedFile& operator=(const MappedFile&) = delete;
  ~MappedFile();

  const uint8_t* data() const { return data_; }
  size_t size() const { return size_; }
  const std::string& path() const { return path_; }

 private:
  void release() noexcept;
  std::string path_;
  const uint8_t* data_ = nullptr;
  size_t size_ = 0;
  bool mapped_ = false;
};

}  // namespace longstream::weights
