#include "tests/host/convert_test_archive.hpp"

#include <bit>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "engine/convert/crc32.hpp"

namespace longstream::testing {

namespace {

void put_le(std::string& out, uint64_t v, int n) {
  for (int i = 0; i < n; ++i) out += static_cast<char>((v >> (8 * i)) & 0xff);
}

}  // namespace

PickleWriter& PickleWriter::unicode(const std::string& s) {
  op('X');
  put_le(out_, s.size(), 4);
  out_ += s;
  return *this;
}

PickleWriter& PickleWriter::integer(int64_t v) {
  if (v >= 0 && v < 256) return byte('K').byte(static_cast<uint8_t>(v));
  if (v >= INT32_MIN && v <= INT32_MAX) {
    op('J');
    put_le(out_, static_cast<uint32_t>(static_cast<int32_t>(v)), 4);
    return *this;
  }
  byte(0x8a).byte(8);
  put_le(out_, static_cast<uint64_t>(v), 8);
  return *this;
}

PickleWriter& PickleWriter::binfloat(double v) {
  op('G');
  uint64_t bits = std::bit_cast<uint64_t>(v);
  for (int i = 7; i >= 0; --i) out_ += static_cast<char>((bits >> (8 * i)) & 0xff);
  return *this;
}

PickleWriter& PickleWriter::global(const std::string& module, const std::string& name) {
  out_ += 'c';
  out_ += module + "\n" + name + "\n";
  return *this;
}

PickleWriter& PickleWriter::int_tuple(const std::vector<int64_t>& values) {
  mark();
  for (int64_t v : values) integer(v);
  return tuple();
}

PickleWriter& PickleWriter::tensor(const std::string& key, int64_t storage_numel, int64_t offset,
                                   const std::vector<int64_t>& shape, const std::vector<int64_t>& strides,
                                   const std::string& storage_type) {
  global("torch._utils", "_rebuild_tensor_v2");
  mark();
  mark().unicode("storage").global("torch", storage_type).unicode(key).unicode("cpu").integer(storage_numel).tuple();
  binpersid();
  integer(offset);
  int_tuple(shape);
  int_tuple(strides);
  newfalse();
  global("collections", "OrderedDict").empty_tuple().reduce();
  tuple();
  return reduce();
}

namespace {

std::string local_header(const ZipInput& e, uint64_t size, uint32_t crc, bool zip64) {
  std::string out;
  put_le(out, 0x04034b50, 4);
  put_le(out, zip64 ? 45 : 20, 2);
  put_le(out, 0, 2);
  put_le(out, e.method, 2);
  put_le(out, 0, 4);
  put_le(out, crc, 4);
  put_le(out, zip64 ? 0xffffffffu : size, 4);
  put_le(out, zip64 ? 0xffffffffu : size, 4);
  put_le(out, e.name.size(), 2);
  put_le(out, zip64 ? 20 : 0, 2);
  out += e.name;
  if (zip64) {  // the local ZIP64 extra only carries the sizes
    put_le(out, 0x0001, 2);
    put_le(out, 16, 2);
    put_le(out, size, 8);
    put_le(out, size, 8);
  }
  return out;
}

std::string central_header(const ZipInput& e, uint64_t size, uint32_t crc, uint64_t local, bool zip64) {
  std::string extra, out;
  if (zip64) {
    put_le(extra, 0x0001, 2);
    put_le(extra, 24, 2);
    put_le(extra, size, 8);
    put_le(extra, size, 8);
    put_le(extra, local, 8);
  }
  put_le(out, 0x02014b50, 4);
  put_le(out, zip64 ? 45 : 20, 2);
  put_le(out, zip64 ? 45 : 20, 2);
  put_le(out, 0, 2);
  put_le(out, e.method, 2);
  put_le(out, 0, 4);
  put_le(out, crc, 4);
  put_le(out, zip64 ? 0xffffffffu : size, 4);
  put_le(out, zip64 ? 0xffffffffu : size, 4);
  put_le(out, e.name.size(), 2);
  put_le(out, extra.size(), 2);
  put_le(out, 0, 2);
  put_le(out, 0, 2);
  put_le(out, 0, 2);
  put_le(out, 0, 4);
  put_le(out, zip64 ? 0xffffffffu : local, 4);
  return out + e.name + extra;
}

std::string end_records(uint64_t count, uint64_t cd_size, uint64_t cd_offset, bool zip64) {
  std::string out;
  if (zip64) {
    const uint64_t z64 = cd_offset + cd_size;
    put_le(out, 0x06064b50, 4);
    put_le(out, 44, 8);
    put_le(out, 45, 2);
    put_le(out, 45, 2);
    put_le(out, 0, 4);
    put_le(out, 0, 4);
    put_le(out, count, 8);
    put_le(out, count, 8);
    put_le(out, cd_size, 8);
    put_le(out, cd_offset, 8);
    put_le(out, 0x07064b50, 4);
    put_le(out, 0, 4);
    put_le(out, z64, 8);
    put_le(out, 1, 4);
  }
  put_le(out, 0x06054b50, 4);
  put_le(out, 0, 2);
  put_le(out, 0, 2);
  put_le(out, zip64 ? 0xffff : count, 2);
  put_le(out, zip64 ? 0xffff : count, 2);
  put_le(out, zip64 ? 0xffffffffu : cd_size, 4);
  put_le(out, zip64 ? 0xffffffffu : cd_offset, 4);
  put_le(out, 0, 2);
  return out;
}

uint32_t crc_of(const std::string& data) {
  return convert::crc32({reinterpret_cast<const uint8_t*>(data.data()), data.size()});
}

}  // namespace

std::string build_zip(const std::vector<ZipInput>& entries, bool zip64) {
  std::string out, central;
  for (const auto& e : entries) {
    const uint64_t local = out.size();
    out += local_header(e, e.data.size(), crc_of(e.data), zip64) + e.data;
    central += central_header(e, e.data.size(), crc_of(e.data), local, zip64);
  }
  const uint64_t cd_offset = out.size();
  return out + central + end_records(entries.size(), central.size(), cd_offset, zip64);
}

void write_sparse_zip(const std::string& path, const std::vector<ZipInput>& before, uint64_t hole_size,
                      const std::vector<ZipInput>& after) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) throw std::runtime_error("cannot create " + path);
  std::string central;
  uint64_t pos = 0;
  size_t count = 0;
  auto emit = [&](const std::string& bytes) {
    if (std::fwrite(bytes.data(), 1, bytes.size(), f) != bytes.size()) throw std::runtime_error("write failed");
    pos += bytes.size();
  };
  auto add = [&](const ZipInput& e) {
    central += central_header(e, e.data.size(), crc_of(e.data), pos, true);
    emit(local_header(e, e.data.size(), crc_of(e.data), true) + e.data);
    ++count;
  };
  for (const auto& e : before) add(e);
  const ZipInput hole{"padding/hole", "", 0};
  central += central_header(hole, hole_size, 0, pos, true);
  emit(local_header(hole, hole_size, 0, true));
  if (fseeko(f, static_cast<off_t>(hole_size), SEEK_CUR) != 0) throw std::runtime_error("seek failed");
  pos += hole_size;
  ++count;
  for (const auto& e : after) add(e);
  const uint64_t cd_offset = pos;
  emit(central + end_records(count, central.size(), cd_offset, true));
  std::fclose(f);
}

std::string build_checkpoint(const std::string& root, const std::string& pickle,
                             const std::vector<std::pair<std::string, std::string>>& storages, bool zip64) {
  std::vector<ZipInput> entries{{root + "/data.pkl", pickle}};
  for (const auto& [key, data] : storages) entries.push_back({root + "/data/" + key, data});
  entries.push_back({root + "/version", "3\n"});
  return build_zip(entries, zip64);
}

std::string float_bytes(const std::vector<float>& values) {
  std::string out(values.size() * 4, '\0');
  std::memcpy(out.data(), values.data(), out.size());
  return out;
}

void write_file(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (!out) throw std::runtime_error("cannot write " + path);
}

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read " + path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace longstream::testing
