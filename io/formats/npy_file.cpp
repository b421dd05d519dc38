#include "io/formats/npy_file.hpp"

#include <cstdint>
#include <cstring>
#include <fstream>
#include <stdexcept>

#include "io/formats/atomic_file.hpp"

namespace longstream::io {

namespace {

std::string shape_tuple(const std::vector<int64_t>& shape) {
  std::string s = "(";
  for (size_t i = 0; i < shape.size(); ++i) {
    if (i) s += ", ";
    s += std::to_string(shape[i]);
  }
  if (shape.size() == 1) s += ",";
  return s + ")";
}

}  // namespace

std::string npy_header_f32(const std::vector<int64_t>& shape) {
  std::string dict = "{'descr': '<f4', 'fortran_order': False, 'shape': " + shape_tuple(shape) + ", }";
  // magic (6) + version (2) + length (2) + dict + padding + '\n', a multiple of 64.
  size_t total = 10 + dict.size() + 1;
  const size_t padded = (total + 63) / 64 * 64;
  dict += std::string(padded - total, ' ');
  dict += '\n';
  std::string header("\x93NUMPY\x01\x00", 8);
  const uint16_t len = uint16_t(dict.size());
  header += char(len & 0xff);
  header += char(len >> 8);
  return header + dict;
}

void write_npy_f32(const std::string& path, const std::vector<int64_t>& shape, std::span<const float> values) {
  size_t count = 1;
  for (int64_t d : shape) {
    if (d < 0) throw std::invalid_argument("npy: negative dimension for " + path);
    count *= size_t(d);
  }
  if (count != values.size())
    throw std::invalid_argument("npy: shape " + shape_tuple(shape) + " does not hold " +
                                std::to_string(values.size()) + " values (" + path + ")");
  AtomicFile out(path);
  out.write(npy_header_f32(shape));
  out.write(values.data(), values.size() * sizeof(float));
  out.commit();
}

namespace {

// Value of 'key' in the header dict, as raw text up to the matching delimiter.
std::string dict_value(const std::string& dict, const std::string& key, const std::string& path) {
  const size_t k = dict.find("'" + key + "'");
  if (k == std::string::npos) throw std::runtime_error(path + ": npy header has no '" + key + "'");
  size_t p = dict.find(':', k);
  if (p == std::string::npos) throw std::runtime_error(path + ": malformed npy header");
  ++p;
  while (p < dict.size() && dict[p] == ' ') ++p;
  if (p >= dict.size()) throw std::runtime_error(path + ": malformed npy header");
  if (dict[p] == '(') {
    const size_t e = dict.find(')', p);
    if (e == std::string::npos) throw std::runtime_error(path + ": malformed npy shape");
    return dict.substr(p, e - p + 1);
  }
  if (dict[p] == '\'') {
    const size_t e = dict.find('\'', p + 1);
    if (e == std::string::npos) throw std::runtime_error(path + ": malformed npy header");
    return dict.substr(p + 1, e - p - 1);
  }
  size_t e = p;
  while (e < dict.size() && dict[e] != ',' && dict[e] != '}') ++e;
  return dict.substr(p, e - p);
}

}  // namespace

NpyArray read_npy(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot open " + path);
  char magic[8];
  if (!in.read(magic, 8) || std::memcmp(magic, "\x93NUMPY", 6) != 0)
    throw std::runtime_error(path + ": not a .npy file");
  const int major = static_cast<unsigned char>(magic[6]);
  uint32_t header_len = 0;
  if (major == 1) {
    unsigned char b[2];
    if (!in.read(reinterpret_cast<char*>(b), 2)) throw std::runtime_error(path + ": truncated npy header");
    header_len = b[0] | (uint32_t(b[1]) << 8);
  } else if (major == 2 || major == 3) {
    unsigned char b[4];
    if (!in.read(reinterpret_cast<char*>(b), 4)) throw std::runtime_error(path + ": truncated npy header");
    header_len = b[0] | (uint32_t(b[1]) << 8) | (uint32_t(b[2]) << 16) | (uint32_t(b[3]) << 24);
  } else {
    throw std::runtime_error(path + ": unsupported npy version " + std::to_string(major));
  }
  if (header_len > (1u << 20)) throw std::runtime_error(path + ": npy header too large");
  std::string dict(header_len, '\0');
  if (!in.read(dict.data(), header_len)) throw std::runtime_error(path + ": truncated npy header");

  NpyArray a;
  a.descr = dict_value(dict, "descr", path);
  if (dict_value(dict, "fortran_order", path) != "False")
    throw std::runtime_error(path + ": Fortran-ordered npy arrays are not supported");
  const std::string shape = dict_value(dict, "shape", path);
  size_t count = 1;
  for (size_t p = 1; p < shape.size();) {
    while (p < shape.size() && (shape[p] == ' ' || shape[p] == ',')) ++p;
    if (p >= shape.size() || shape[p] == ')') break;
    size_t used = 0;
    long long d = 0;
    try {
      d = std::stoll(shape.substr(p), &used);
    } catch (const std::logic_error&) {  // std::invalid_argument, std::out_of_range
      throw std::runtime_error(path + ": malformed npy shape " + shape);
    }
    if (d < 0) throw std::runtime_error(path + ": negative npy dimension");
    if (d > 0 && count > SIZE_MAX / 8 / size_t(d)) throw std::runtime_error(path + ": npy shape " + shape + " is too large");
    a.shape.push_back(d);
    count *= size_t(d);
    p += used;
  }
  size_t elem = 0;
  if (a.descr == "<f4") elem = 4;
  else if (a.descr == "<f8") elem = 8;
  else throw std::runtime_error(path + ": npy dtype " + a.descr + " is not float32 or float64");
  // Check the size against the file before allocating (same message as the read below).
  const std::streampos data_start = in.tellg();
  in.seekg(0, std::ios::end);
  const uint64_t available = uint64_t(std::streamoff(in.tellg() - data_start));
  in.seekg(data_start);
  if (count * elem > available) throw std::runtime_error(path + ": npy data shorter than its shape");
  std::vector<char> raw(count * elem);
  if (!in.read(raw.data(), std::streamsize(raw.size())))
    throw std::runtime_error(path + ": npy data shorter than its shape");
  a.values.resize(count);
  for (size_t i = 0; i < count; ++i) {
    if (elem == 4) {
      float f;
      std::memcpy(&f, raw.data() + 4 * i, 4);
      a.values[i] = f;
    } else {
      std::memcpy(&a.values[i], raw.data() + 8 * i, 8);
    }
  }
  return a;
}

}  // namespace longstream::io
