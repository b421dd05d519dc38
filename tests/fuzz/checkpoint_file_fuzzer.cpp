// Fuzzes the session checkpoint container (stream::decode_checkpoint): it must accept
// the bytes or throw CheckpointError, and what it accepts must encode back to the same
// bytes. Since a mutated input rarely keeps its CRC-32, the same bytes are also tried
// with the checksum made right, so the section table behind it is reached too.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>
#include <string>

#include "engine/convert/crc32.hpp"
#include "engine/stream/checkpoint_file.hpp"
#include "tests/fuzz/fuzz_targets.hpp"

namespace longstream::fuzz {
namespace {

constexpr size_t kPrefixBytes = 20, kCrcBytes = 4;

bool decode_and_check(const std::string& bytes) {
  stream::CheckpointFile file;
  try {
    file = stream::decode_checkpoint(bytes);
  } catch (const stream::CheckpointError&) {
    return false;
  }
  if (stream::encode_checkpoint(file) != bytes) throw InvariantError("re-encoding an accepted checkpoint changes its bytes");
  return true;
}

}  // namespace

bool checkpoint_file(const uint8_t* data, size_t size) {
  std::string bytes(reinterpret_cast<const char*>(data), size);
  const bool accepted = decode_and_check(bytes);
  if (bytes.size() >= kPrefixBytes + kCrcBytes) {
    const auto payload = std::span(reinterpret_cast<const uint8_t*>(bytes.data()) + kPrefixBytes,
                                   bytes.size() - kPrefixBytes - kCrcBytes);
    const uint32_t crc = convert::crc32(payload);
    std::memcpy(bytes.data() + bytes.size() - kCrcBytes, &crc, kCrcBytes);
    decode_and_check(bytes);
  }
  return accepted;
}

}  // namespace longstream::fuzz
