#pragma once
// NumPy .npy files (format version 1.0 written; 1.0-3.0 read), little-endian,
// C order. Written arrays are float32 ('<f4'), readable by numpy.load.
#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace longstream::io {

// Written whole or not at all (atomic_file.hpp); a failed write is a WriteFailed.
void write_npy_f32(const std::string& path, const std::vector<int64_t>& shape, std::span<const float> values);

struct NpyArray {
  std::string descr;             // e.g. "<f4"
  std::vector<int64_t> shape;
  std::vector<double> values;    // converted from '<f4' or '<f8'
};

// Reads a float32 or float64 array; anything else is an error naming the file.
NpyArray read_npy(const std::string& path);

// The header block (magic through the padding newline) for a float32 array.
std::string npy_header_f32(const std::vector<int64_t>& shape);

}  // namespace longstream::io
