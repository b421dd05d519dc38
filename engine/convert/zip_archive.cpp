#include "engine/convert/zip_archive.hpp"

#include <algorithm>

#include "engine/convert/crc32.hpp"

namespace longstream::convert {

namespace {

constexpr uint32_t kLocalHeaderSig = 0x04034b50;
constexpr uint32_t kCentralHeaderSig = 0x02014b50;
constexpr uint32_t kEndOfDirSig = 0x06054b50;
constexpr uint32_t kZip64EndOfDirSig = 0x06064b50;
constexpr uint32_t kZip64LocatorSig = 0x07064b50;
constexpr size_t kEndOfDirSize = 22;
constexpr size_t kCentralHeaderSize = 46;
constexpr size_t kLocalHeaderSize = 30;
constexpr size_t kZip64EndOfDirSize = 56;
constexpr size_t kZip64LocatorSize = 20;

// Bounds-checked little-endian reads over the mapped bytes.
class Reader {
 public:
  Reader(const uint8_t* bytes, size_t size) : bytes_(bytes), size_(size) {}
  bool fits(uint64_t offset, uint64_t n) const { return offset <= size_ && n <= size_ - offset; }
  uint64_t le(uint64_t offset, int n) const {
    uint64_t v = 0;
    for (int i = n - 1; i >= 0; --i) v = (v << 8) | bytes_[offset + static_cast<uint64_t>(i)];
    return v;
  }
  uint16_t u16(uint64_t o) const { return static_cast<uint16_t>(le(o, 2)); }
  uint32_t u32(uint64_t o) const { return static_cast<uint32_t>(le(o, 4)); }
  uint64_t u64(uint64_t o) const { return le(o, 8); }

 private:
  const uint8_t* bytes_;
  size_t size_;
};

std::string printable(const uint8_t* p, size_t n) {
  std::string s;
  for (size_t i = 0; i < n && i < 120; ++i) s += (p[i] >= 0x20 && p[i] < 0x7f) ? static_cast<char>(p[i]) : '?';
  return s;
}

}  // namespace

void ZipArchive::fail(const std::string& problem) const { throw CheckpointError(label_ + ": " + problem); }

ZipArchive ZipArchive::open(const std::string& path) {
  ZipArchive zip;
  zip.label_ = path;
  try {
    zip.map_ = std::make_shared<weights::MappedFile>(path);
  } catch (const weights::MappedFileError& e) {
    throw CheckpointError(e.what());
  }
  zip.bytes_ = zip.map_->data();
  zip.size_ = zip.map_->size();
  zip.parse();
  return zip;
}

ZipArchive ZipArchive::from_memory(const uint8_t* bytes, size_t size, std::string label) {
  ZipArchive zip;
  zip.label_ = std::move(label);
  zip.bytes_ = bytes;
  zip.size_ = size;
  zip.parse();
  return zip;
}

const ZipEntry* ZipArchive::find(const std::string& name) const {
  auto it = index_.find(name);
  return it == index_.end() ? nullptr : &entries_[it->second];
}

void ZipArchive::verify_crc(const ZipEntry& entry) const {
#ifdef FUZZING_BUILD_MODE_UNSAFE_FOR_PRODUCTION
  // Fuzz builds only (tests/fuzz/CMakeLists.txt defines the macro): a mutated entry
  // would almost always fail its CRC-32 here, so the fuzzer would never reach the
  // pickle or the tensor copy. Every other build verifies the checksum.
  (void)entry;
  return;
#else
  uint32_t actual = crc32(data(entry));
  if (actual != entry.crc32) fail("entry '" + entry.name + "' is corrupt (CRC-32 mismatch)");
#endif
}

void ZipArchive::parse() {
  Reader r(bytes_, size_);
  if (size_ < kEndOfDirSize) fail("not a ZIP archive (" + std::to_string(size_) + " bytes, too short)");

  // The end-of-central-directory record sits in the last 64 KiB + 22 bytes (comment).
  uint64_t eocd = UINT64_MAX;
  const uint64_t lowest = size_ > kEndOfDirSize + 0xffff ? size_ - kEndOfDirSize - 0xffff : 0;
  for (uint64_t pos = size_ - kEndOfDirSize + 1; pos-- > lowest;) {
    if (r.u32(pos) == kEndOfDirSig && pos + kEndOfDirSize + r.u16(pos + 20) <= size_) {
      eocd = pos;
      break;
    }
  }
  if (eocd == UINT64_MAX)
    fail("not a ZIP archive or truncated (no end-of-central-directory record); PyTorch checkpoints saved "
         "with _use_new_zipfile_serialization=False are not supported");

  uint64_t disk = r.u16(eocd + 4), cd_disk = r.u16(eocd + 6);
  uint64_t count = r.u16(eocd + 10), cd_size = r.u32(eocd + 12), cd_offset = r.u32(eocd + 16);
  const bool saturated = count == 0xffff || cd_size == 0xffffffff || cd_offset == 0xffffffff;
  const bool has_locator = eocd >= kZip64LocatorSize && r.u32(eocd - kZip64LocatorSize) == kZip64LocatorSig;
  const uint64_t z64 = has_locator ? r.u64(eocd - kZip64LocatorSize + 8) : 0;
  const bool has_zip64 = has_locator && r.fits(z64, kZip64EndOfDirSize) && r.u32(z64) == kZip64EndOfDirSig;
  if (has_zip64) {
    disk = r.u32(z64 + 16);
    cd_disk = r.u32(z64 + 20);
    count = r.u64(z64 + 32);
    cd_size = r.u64(z64 + 40);
    cd_offset = r.u64(z64 + 48);
  } else if (saturated) {
    fail("ZIP64 end-of-central-directory record is missing or outside the file (truncated?)");
  }
  if (disk != 0 || cd_disk != 0) fail("multi-volume ZIP archives are not supported");
  if (!r.fits(cd_offset, cd_size)) fail("central directory lies outside the file (truncated?)");
  if (count > cd_size / kCentralHeaderSize) fail("central directory is too small for its " + std::to_string(count) + " entries");

  entries_.reserve(static_cast<size_t>(count));
  uint64_t pos = cd_offset;
  const uint64_t cd_end = cd_offset + cd_size;
  for (uint64_t i = 0; i < count; ++i) {
    if (pos + kCentralHeaderSize > cd_end || r.u32(pos) != kCentralHeaderSig)
      fail("central directory entry " + std::to_string(i) + " is corrupt");
    const uint16_t flags = r.u16(pos + 8), method = r.u16(pos + 10);
    const uint32_t crc = r.u32(pos + 16);
    uint64_t comp = r.u32(pos + 20), uncomp = r.u32(pos + 24);
    const uint16_t name_len = r.u16(pos + 28), extra_len = r.u16(pos + 30), comment_len = r.u16(pos + 32);
    uint64_t local = r.u32(pos + 42);
    const uint64_t next = pos + kCentralHeaderSize + name_len + extra_len + comment_len;
    if (next > cd_end) fail("central directory entry " + std::to_string(i) + " runs past the directory");
    std::string name(reinterpret_cast<const char*>(bytes_ + pos + kCentralHeaderSize), name_len);

    // ZIP64 extended information: 8-byte values for the fields saturated at 0xffffffff.
    uint64_t extra = pos + kCentralHeaderSize + name_len;
    const uint64_t extra_end = extra + extra_len;
    while (extra + 4 <= extra_end) {
      const uint16_t id = r.u16(extra), len = r.u16(extra + 2);
      if (extra + 4 + len > extra_end) fail("entry '" + printable(bytes_ + pos + kCentralHeaderSize, name_len) + "' has a corrupt extra field");
      if (id == 0x0001) {
        uint64_t f = extra + 4;
        const uint64_t f_end = f + len;
        auto take = [&](uint64_t& field) {
          if (field != 0xffffffff) return;
          if (f + 8 > f_end) fail("entry '" + printable(bytes_ + pos + kCentralHeaderSize, name_len) + "' has a truncated ZIP64 field");
          field = r.u64(f);
          f += 8;
        };
        take(uncomp);
        take(comp);
        take(local);
      }
      extra += 4 + len;
    }

    const std::string shown = printable(bytes_ + pos + kCentralHeaderSize, name_len);
    if (flags & 0x1) fail("entry '" + shown + "' is encrypted");
    if (method != 0)
      fail("entry '" + shown + "' is compressed (method " + std::to_string(method) +
           "); PyTorch checkpoints store their entries uncompressed");
    if (comp != uncomp) fail("entry '" + shown + "' is stored but its sizes differ");
    if (!r.fits(local, kLocalHeaderSize) || r.u32(local) != kLocalHeaderSig)
      fail("local header of entry '" + shown + "' is missing or outside the file (truncated?)");
    const uint64_t local_name_len = r.u16(local + 26);
    const uint64_t data = local + kLocalHeaderSize + local_name_len + r.u16(local + 28);
    if (!r.fits(local, data - local)) fail("local header of entry '" + shown + "' runs past the end of the file");
    if (local_name_len != name_len ||
        !std::equal(bytes_ + local + kLocalHeaderSize, bytes_ + local + kLocalHeaderSize + name_len,
                    bytes_ + pos + kCentralHeaderSize))
      fail("local header of entry '" + shown + "' does not match the central directory");
    if (!r.fits(data, uncomp))
      fail("entry '" + shown + "' (" + std::to_string(uncomp) + " bytes) runs past the end of the file (truncated?)");

    if (!index_.emplace(name, entries_.size()).second) fail("entry '" + shown + "' appears twice");
    entries_.push_back({std::move(name), data, uncomp, crc});
    pos = next;
  }
}

}  // namespace longstream::convert
