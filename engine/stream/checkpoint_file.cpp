#include "engine/stream/checkpoint_file.hpp"

#include <bit>
#include <istream>
#include <iterator>
#include <ostream>
#include <set>
#include <span>

#include "engine/convert/crc32.hpp"

namespace longstream::stream {

static_assert(std::endian::native == std::endian::little, "checkpoints are written little-endian");

namespace {

constexpr size_t kPrefixBytes = sizeof kCheckpointMagic + 4 + 8, kCrcBytes = 4;

uint32_t payload_crc(std::string_view payload) {
  return convert::crc32(std::span(reinterpret_cast<const uint8_t*>(payload.data()), payload.size()));
}

[[noreturn]] void corrupt(const std::string& what) { throw CheckpointError("checkpoint " + what); }

}  // namespace

void CheckpointFile::add(std::string name, std::string bytes) { sections.emplace_back(std::move(name), std::move(bytes)); }

const std::string& CheckpointFile::section(std::string_view name) const {
  for (const auto& [n, bytes] : sections)
    if (n == name) return bytes;
  corrupt("has no section '" + std::string(name) + "'");
}

std::string encode_checkpoint(const CheckpointFile& file) {
  ByteWriter payload;
  payload.put<uint32_t>(uint32_t(file.sections.size()));
  for (const auto& [name, bytes] : file.sections) {
    payload.put<uint32_t>(uint32_t(name.size()));
    payload.put_raw(name);
    payload.put<uint64_t>(bytes.size());
    payload.put_raw(bytes);
  }
  const std::string body = payload.take();
  ByteWriter out;
  out.put_raw(std::string_view(kCheckpointMagic, sizeof kCheckpointMagic));
  out.put<uint32_t>(kCheckpointVersion);
  out.put<uint64_t>(body.size());
  out.put_raw(body);
  out.put<uint32_t>(payload_crc(body));
  return out.take();
}

CheckpointFile decode_checkpoint(std::string_view bytes) {
  if (bytes.size() < kPrefixBytes || std::memcmp(bytes.data(), kCheckpointMagic, sizeof kCheckpointMagic) != 0)
    corrupt("is not a longstream-vk session checkpoint (no LSVKCKPT magic)");
  ByteReader prefix(bytes.substr(sizeof kCheckpointMagic, 12), "prefix");
  const auto version = prefix.get<uint32_t>();
  if (version != kCheckpointVersion)
    corrupt("has format version " + std::to_string(version) + "; this build reads version " +
            std::to_string(kCheckpointVersion));
  const auto size = prefix.get<uint64_t>();
  const size_t rest = bytes.size() - kPrefixBytes;
  if (rest < kCrcBytes || size > rest - kCrcBytes)
    corrupt("is truncated: " + std::to_string(bytes.size()) + " bytes, the header announces " +
            std::to_string(size) + " bytes of sections");
  if (size != rest - kCrcBytes) corrupt("has " + std::to_string(rest - kCrcBytes - size) + " bytes after its end");
  const std::string_view body = bytes.substr(kPrefixBytes, size);
  uint32_t stored;
  std::memcpy(&stored, bytes.data() + kPrefixBytes + size, sizeof stored);
  if (stored != payload_crc(body)) corrupt("is corrupt: the CRC-32 of its sections does not match");

  ByteReader payload(body, "table");
  CheckpointFile file;
  std::set<std::string, std::less<>> names;
  const auto count = payload.get<uint32_t>();
  for (uint32_t i = 0; i < count; ++i) {
    std::string name(payload.get_raw(payload.get<uint32_t>()));
    const auto n = payload.get<uint64_t>();
    std::string data(payload.get_raw(size_t(n)));
    if (!names.insert(name).second) corrupt("holds section '" + name + "' twice");
    file.add(std::move(name), std::move(data));
  }
  payload.finish();
  return file;
}

void write_checkpoint(std::ostream& out, const CheckpointFile& file) {
  const std::string bytes = encode_checkpoint(file);
  out.write(bytes.data(), std::streamsize(bytes.size()));
  out.flush();
  if (!out) throw CheckpointError("could not write the checkpoint (" + std::to_string(bytes.size()) + " bytes)");
}

CheckpointFile read_checkpoint(std::istream& in) {
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw CheckpointError("could not read the checkpoint");
  return decode_checkpoint(bytes);
}

std::string_view ByteReader::take(size_t n) {
  if (n > bytes_.size() - pos_) fail("is truncated");
  const std::string_view out = bytes_.substr(pos_, n);
  pos_ += n;
  return out;
}

void ByteReader::finish() const {
  if (pos_ != bytes_.size()) fail("has " + std::to_string(bytes_.size() - pos_) + " unread bytes");
}

void ByteReader::fail(const std::string& what) const {
  throw CheckpointError("checkpoint section '" + section_ + "' " + what);
}

}  // namespace longstream::stream
