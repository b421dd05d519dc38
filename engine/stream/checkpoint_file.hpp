#pragma once
// The container of a session checkpoint (docs/streaming.md, "Checkpoints"): named
// sections of bytes behind a magic, a format version and a CRC-32 of the payload.
// Host code only (no device), so the fuzzer and host_tests read it too.
//
//   offset  size  field
//   0       8     magic "LSVKCKPT"
//   8       4     format version (u32, little-endian like every number here)
//   12      8     payload bytes (u64)
//   20      ...   payload: u32 section count, then per section u32 name length, the name,
//                 u64 size, the bytes
//   end     4     CRC-32 (IEEE) of the payload
//
// ByteWriter / ByteReader lay out a section's fields; a reader past the end of its
// section throws CheckpointError naming the section.
#include <cstdint>
#include <cstring>
#include <iosfwd>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

namespace longstream::stream {

// A checkpoint that cannot be read or does not belong to the session asked for.
class CheckpointError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

inline constexpr char kCheckpointMagic[8] = {'L', 'S', 'V', 'K', 'C', 'K', 'P', 'T'};
inline constexpr uint32_t kCheckpointVersion = 1;

struct CheckpointFile {
  std::vector<std::pair<std::string, std::string>> sections;  // in writing order, names unique

  void add(std::string name, std::string bytes);
  // Throws CheckpointError when the section is missing.
  const std::string& section(std::string_view name) const;
};

std::string encode_checkpoint(const CheckpointFile& file);
// Throws CheckpointError: bad magic, another version, truncated, trailing bytes, a
// checksum mismatch, duplicate sections.
CheckpointFile decode_checkpoint(std::string_view bytes);

// Whole streams; errors of the stream itself become CheckpointError.
void write_checkpoint(std::ostream& out, const CheckpointFile& file);
CheckpointFile read_checkpoint(std::istream& in);

class ByteWriter {
 public:
  template <typename T>
  void put(const T& value) {
    static_assert(std::is_trivially_copyable_v<T>);
    bytes_.append(reinterpret_cast<const char*>(&value), sizeof value);
  }
  template <typename T>
  void put_array(const T* values, size_t count) {
    static_assert(std::is_trivially_copyable_v<T>);
    put<uint64_t>(count);
    bytes_.append(reinterpret_cast<const char*>(values), count * sizeof(T));
  }
  void put_string(std::string_view s) { put_array(s.data(), s.size()); }
  void put_raw(std::string_view s) { bytes_.append(s); }  // no count
  std::string take() { return std::move(bytes_); }

 private:
  std::string bytes_;
};

class ByteReader {
 public:
  ByteReader(std::string_view bytes, std::string section) : bytes_(bytes), section_(std::move(section)) {}

  template <typename T>
  T get() {
    static_assert(std::is_trivially_copyable_v<T>);
    T value;
    std::memcpy(&value, take(sizeof value).data(), sizeof value);
    return value;
  }
  // An array written by put_array; `expected` (when not -1) is the count it must have.
  template <typename T>
  std::vector<T> get_array(int64_t expected = -1) {
    static_assert(std::is_trivially_copyable_v<T>);
    const uint64_t count = get<uint64_t>();
    if (expected >= 0 && count != uint64_t(expected)) fail("holds " + std::to_string(count) + " values, expected " + std::to_string(expected));
    if (count > (bytes_.size() - pos_) / sizeof(T)) fail("is truncated");
    std::vector<T> out(count);
    if (count) std::memcpy(out.data(), take(count * sizeof(T)).data(), count * sizeof(T));
    return out;
  }
  std::string get_string() {
    auto chars = get_array<char>();
    return std::string(chars.begin(), chars.end());
  }
  std::string_view get_raw(size_t n) { return take(n); }
  // Throws unless every byte was read.
  void finish() const;
  [[noreturn]] void fail(const std::string& what) const;

 private:
  std::string_view take(size_t n);

  std::string_view bytes_;
  size_t pos_ = 0;
  std::string section_;
};

}  // namespace longstream::stream
