#include "io/formats/npy_file.hpp"

#include <cstdint>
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

}  // namespace longstream::io
