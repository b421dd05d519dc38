#pragma once
// Read-only view of an uncompressed ("stored") ZIP archive, as torch.save writes it,
// including ZIP64 archives (the released checkpoint is larger than 4 GiB). The file is
// memory-mapped; every offset in the directory is checked against the file size
// before use.
//
//   ZipArchive zip = ZipArchive::open("50_longstream.pt");
//   const ZipEntry* e = zip.find("archive/data.pkl");
//   std::span<const uint8_t> bytes = zip.data(*e);
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <unordered_map>
#include <vector>

#include "engine/convert/checkpoint_error.hpp"
#include "engine/weights/mapped_file.hpp"

namespace longstream::convert {

struct ZipEntry {
  std::string name;
  uint64_t data_offset = 0;  // start of the entry's bytes in the archive
  uint64_t size = 0;
  uint32_t crc32 = 0;
};

class ZipArchive {
 public:
  // Throws CheckpointError ("<path>: ...") if the file is not a readable stored ZIP.
  static ZipArchive open(const std::string& path);
  // `bytes` must outlive the archive.
  static ZipArchive from_memory(const uint8_t* bytes, size_t size, std::string label);

  const std::string& label() const { return label_; }
  const std::vector<ZipEntry>& entries() const { return entries_; }
  const ZipEntry* find(const std::string& name) const;
  std::span<const uint8_t> data(const ZipEntry& entry) const { return {bytes_ + entry.data_offset, entry.size}; }
  // Throws CheckpointError if the entry's CRC-32 does not match its bytes. Fuzz builds
  // (FUZZING_BUILD_MODE_UNSAFE_FOR_PRODUCTION defined) skip the check.
  void verify_crc(const ZipEntry& entry) const;

 private:
  void parse();
  [[noreturn]] void fail(const std::string& problem) const;

  std::string label_;
  std::shared_ptr<weights::MappedFile> map_;
  const uint8_t* bytes_ = nullptr;
  size_t size_ = 0;
  std::vector<ZipEntry> entries_;
  std::unordered_map<std::string, size_t> index_;
};

}  // namespace longstream::convert
