#pragma once
// Test-only builders for hand-made PyTorch-style checkpoints: raw pickle opcodes and
// stored ZIP archives (optionally with ZIP64 records), so the converter's bad-input
// paths can be exercised without Python.
#include <cstdint>
#include <string>
#include <vector>

namespace longstream::testing {

class PickleWriter {
 public:
  PickleWriter& op(char c) { out_ += c; return *this; }
  PickleWriter& byte(uint8_t b) { out_ += static_cast<char>(b); return *this; }
  PickleWriter& proto(int v = 2) { return byte(0x80).byte(static_cast<uint8_t>(v)); }
  PickleWriter& mark() { return op('('); }
  PickleWriter& stop() { return op('.'); }
  PickleWriter& empty_dict() { return op('}'); }
  PickleWriter& empty_tuple() { return op(')'); }
  PickleWriter& empty_list() { return op(']'); }
  PickleWriter& tuple() { return op('t'); }
  PickleWriter& setitem() { return op('s'); }
  PickleWriter& setitems() { return op('u'); }
  PickleWriter& reduce() { return op('R'); }
  PickleWriter& newfalse() { return byte(0x89); }
  PickleWriter& none() { return op('N'); }
  PickleWriter& binpersid() { return op('Q'); }
  PickleWriter& unicode(const std::string& s);
  PickleWriter& integer(int64_t v);  // BININT1 / BININT / LONG1
  PickleWriter& binfloat(double v);
  PickleWriter& global(const std::string& module, const std::string& name);
  PickleWriter& int_tuple(const std::vector<int64_t>& values);
  // torch._utils._rebuild_tensor_v2 over a FloatStorage (or `storage_type`).
  PickleWriter& tensor(const std::string& key, int64_t storage_numel, int64_t offset,
                       const std::vector<int64_t>& shape, const std::vector<int64_t>& strides,
                       const std::string& storage_type = "FloatStorage");
  const std::string& bytes() const { return out_; }

 private:
  std::string out_;
};

struct ZipInput {
  std::string name;
  std::string data;
  uint16_t method = 0;  // 0 = stored; anything else only to test the rejection
};

// A stored ZIP archive. With `zip64`, every size/offset field is saturated and the
// real values go into ZIP64 extra fields and a ZIP64 end-of-central-directory.
std::string build_zip(const std::vector<ZipInput>& entries, bool zip64 = false);

// A ZIP64 archive on disk with a `hole_size`-byte entry (a sparse hole, never read,
// CRC not set) between `before` and `after`, to place entries beyond 4 GiB cheaply.
void write_sparse_zip(const std::string& path, const std::vector<ZipInput>& before, uint64_t hole_size,
                      const std::vector<ZipInput>& after);

// `<root>/data.pkl`, `<root>/data/<key>` for each storage, `<root>/version`.
std::string build_checkpoint(const std::string& root, const std::string& pickle,
                             const std::vector<std::pair<std::string, std::string>>& storages,
                             bool zip64 = false);

// Float values as raw little-endian bytes.
std::string float_bytes(const std::vector<float>& values);

void write_file(const std::string& path, const std::string& bytes);
std::string read_file(const std::string& path);

}  // namespace longstream::testing
