#pragma once
// A ROS 2 message body in CDR (plain, little endian: the XCDR1 encoding ROS 2's default
// middleware writes and MCAP's "cdr" message encoding names): the 4-byte encapsulation
// header 00 01 00 00, then the fields in order, each primitive aligned to its own size
// (8 at most), counted from the end of that header. Strings are a uint32 length that
// includes a terminating NUL, the bytes, the NUL; a sequence is a uint32 count, then its
// elements; a fixed array has no count.
//
//   CdrWriter w;  w.i32(sec); w.u32(nanosec); w.str("world");  auto bytes = w.take();
#include <cstdint>
#include <cstring>
#include <span>
#include <string_view>
#include <vector>

namespace longstream::io {

class CdrWriter {
 public:
  CdrWriter() : bytes_{0x00, 0x01, 0x00, 0x00} {}

  void u8(uint8_t v) { bytes_.push_back(v); }
  void boolean(bool v) { u8(v ? 1 : 0); }
  void u32(uint32_t v) { put(v); }
  void i32(int32_t v) { put(v); }
  void f32(float v) { put(v); }
  void f64(double v) { put(v); }
  void str(std::string_view s) {
    u32(uint32_t(s.size() + 1));
    bytes_.insert(bytes_.end(), s.begin(), s.end());
    bytes_.push_back(0);
  }
  void sequence_length(size_t n) { u32(uint32_t(n)); }
  // uint8[]: the count, then the bytes as they are.
  void byte_sequence(std::span<const uint8_t> data) {
    sequence_length(data.size());
    bytes_.insert(bytes_.end(), data.begin(), data.end());
  }
  // The bytes of elements already in CDR layout (e.g. float32 values of a 32FC1 image).
  void raw(const void* data, size_t size) {
    const auto* p = static_cast<const uint8_t*>(data);
    bytes_.insert(bytes_.end(), p, p + size);
  }

  size_t size() const { return bytes_.size(); }
  std::vector<uint8_t> take() { return std::move(bytes_); }

 private:
  static constexpr size_t kHeader = 4;  // alignment counts from after the encapsulation header
  template <typename T>
  void put(T v) {
    const size_t align = sizeof(T) < 8 ? sizeof(T) : 8;
    while ((bytes_.size() - kHeader) % align) bytes_.push_back(0);
    uint8_t b[sizeof(T)];
    std::memcpy(b, &v, sizeof(T));  // the host is little-endian (as every writer here assumes)
    bytes_.insert(bytes_.end(), b, b + sizeof(T));
  }
  std::vector<uint8_t> bytes_;
};

}  // namespace longstream::io
