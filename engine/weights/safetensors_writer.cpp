// Safetensors writer: header padded with spaces to a multiple of 8 bytes (so the data
// block is 8-byte aligned), tensors back to back in insertion order, written to a
// temporary file in the destination folder and renamed into place.
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "engine/weights/safetensors.hpp"

namespace longstream::weights {

namespace {

using Json = nlohmann::ordered_json;

[[noreturn]] void fail(const std::string& path, const std::string& problem) {
  throw SafetensorsError(path + ": " + problem);
}

// Owns the temporary file until commit(); removes it on every failure path.
class TempFile {
 public:
  explicit TempFile(const std::string& target) : target_(target) {
    static std::atomic<unsigned> counter{0};
    path_ = target + ".tmp-" + std::to_string(::getpid()) + "-" + std::to_string(counter++);
    fd_ = ::open(path_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
    if (fd_ < 0) fail(target, std::string("cannot create a temporary file next to it: ") + std::strerror(errno));
  }
  TempFile(const TempFile&) = delete;
  TempFile& operator=(const TempFile&) = delete;
  ~TempFile() {
    if (fd_ >= 0) ::close(fd_);
    if (!committed_) ::unlink(path_.c_str());
  }

  void write(const void* data, size_t n) {
    const auto* p = static_cast<const uint8_t*>(data);
    while (n > 0) {
      ssize_t w = ::write(fd_, p, n);
      if (w < 0 && errno == EINTR) continue;
      if (w <= 0) fail(target_, std::string("write failed: ") + std::strerror(errno));
      p += w;
      n -= static_cast<size_t>(w);
    }
  }

  void commit(bool overwrite) {
    if (::fsync(fd_) != 0) fail(target_, std::string("fsync failed: ") + std::strerror(errno));
    int rc = ::close(fd_);
    fd_ = -1;
    if (rc != 0) fail(target_, std::string("close failed: ") + std::strerror(errno));
    if (overwrite) {
      if (::rename(path_.c_str(), target_.c_str()) != 0)
        fail(target_, std::string("cannot rename the temporary file into place: ") + std::strerror(errno));
    } else {
      // link() fails with EEXIST instead of replacing: no window for a race.
      if (::link(path_.c_str(), target_.c_str()) == 0) {
        ::unlink(path_.c_str());
      } else {
        if (errno == EEXIST) fail(target_, "refusing to overwrite an existing file");
        // Filesystems without hard links: check, then rename (a small race is accepted).
        if (::access(target_.c_str(), F_OK) == 0) fail(target_, "refusing to overwrite an existing file");
        if (::rename(path_.c_str(), target_.c_str()) != 0)
          fail(target_, std::string("cannot rename the temporary file into place: ") + std::strerror(errno));
      }
    }
    committed_ = true;
  }

 private:
  std::string target_, path_;
  int fd_ = -1;
  bool committed_ = false;
};

}  // namespace

size_t SafetensorsWriter::checked_nbytes(const std::string& name, DType dtype,
                                         const std::vector<int64_t>& shape) const {
  if (name.empty()) throw SafetensorsError("safetensors writer: empty tensor name");
  if (name == "__metadata__") throw SafetensorsError("safetensors writer: '__metadata__' is not a tensor name");
  for (const auto& e : entries_)
    if (e.name == name) throw SafetensorsError("safetensors writer: duplicate tensor '" + name + "'");
  uint64_t n = dtype_size(dtype);
  for (int64_t d : shape) {
    if (d < 0) throw SafetensorsError("safetensors writer: tensor '" + name + "' has a negative dimension");
    if (d != 0 && n > (1ull << 62) / static_cast<uint64_t>(d))
      throw SafetensorsError("safetensors writer: tensor '" + name + "' is too large");
    n *= static_cast<uint64_t>(d);
  }
  return static_cast<size_t>(n);
}

void SafetensorsWriter::add(const std::string& name, DType dtype, std::vector<int64_t> shape,
                            const void* data, size_t nbytes) {
  const size_t expected = checked_nbytes(name, dtype, shape);
  if (nbytes != expected)
    throw SafetensorsError("safetensors writer: tensor '" + name + "' needs " + std::to_string(expected) +
                           " bytes, got " + std::to_string(nbytes));
  const auto* p = static_cast<const uint8_t*>(data);
  entries_.push_back({name, dtype, std::move(shape), std::vector<uint8_t>(p, p + nbytes), nbytes, {}});
}

void SafetensorsWriter::add_deferred(const std::string& name, DType dtype, std::vector<int64_t> shape,
                                     Producer produce) {
  const size_t nbytes = checked_nbytes(name, dtype, shape);
  if (!produce) throw SafetensorsError("safetensors writer: tensor '" + name + "' has no producer");
  entries_.push_back({name, dtype, std::move(shape), {}, nbytes, std::move(produce)});
}

void SafetensorsWriter::set_metadata(const std::string& key, const std::string& value) {
  metadata_[key] = value;
}

uint64_t SafetensorsWriter::data_bytes() const {
  uint64_t total = 0;
  for (const auto& e : entries_) total += e.nbytes;
  return total;
}

void SafetensorsWriter::write(const std::string& path, bool overwrite) const {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!overwrite && fs::exists(path, ec)) fail(path, "refusing to overwrite an existing file");
  if (fs::is_directory(path, ec)) fail(path, "is a directory");

  Json header = Json::object();
  if (!metadata_.empty()) {
    Json meta = Json::object();
    for (const auto& [k, v] : metadata_) meta[k] = v;
    header["__metadata__"] = std::move(meta);
  }
  uint64_t offset = 0;
  for (const auto& e : entries_) {
    header[e.name] = {{"dtype", dtype_name(e.dtype)}, {"shape", e.shape}, {"data_offsets", {offset, offset + e.nbytes}}};
    offset += e.nbytes;
  }
  std::string text = header.dump();
  text.append((8 - text.size() % 8) % 8, ' ');

  TempFile out(path);
  uint8_t len[8];
  for (int i = 0; i < 8; ++i) len[i] = static_cast<uint8_t>(static_cast<uint64_t>(text.size()) >> (8 * i));
  out.write(len, sizeof len);
  out.write(text.data(), text.size());
  std::vector<uint8_t> buffer;
  for (const auto& e : entries_) {
    if (!e.produce) {
      out.write(e.bytes.data(), e.bytes.size());
      continue;
    }
    buffer.assign(e.nbytes, 0);
    e.produce(buffer.data(), buffer.size());
    out.write(buffer.data(), buffer.size());
  }
  out.commit(overwrite);
}

}  // namespace longstream::weights
