#pragma once
// NumPy .npy files (format version 1.0 written; 1.0-3.0 read), little-endian,
// C order. Written arrays are float32 ('<f4'), readable by numpy.load. The reader is the
// evaluation's (engine/eval/npy_reader.hpp), named here for the CLI's readers too.
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "engine/eval/npy_reader.hpp"

namespace longstream::io {

using eval::NpyArray;
using eval::read_npy;

// Written whole or not at all (atomic_file.hpp); a failed write is a WriteFailed.
void write_npy_f32(const std::string& path, const std::vector<int64_t>& shape, std::span<const float> values);

// The header block (magic through the padding newline) for a float32 array.
std::string npy_header_f32(const std::vector<int64_t>& shape);

}  // namespace longstream::io
