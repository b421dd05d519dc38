#pragma once
// Binary little-endian PLY point clouds in the official layout (spec section 10.7):
// header ply / format binary_little_endian 1.0 / element vertex N / property float
// x, y, z / [property uchar red, green, blue] / end_header, then packed records
// (3 x f32 LE [+ 3 x u8]: 15 bytes with colour). The reader is the evaluation's
// (engine/eval/ply_reader.hpp), named here for the CLI's readers too.
#include <cstdint>
#include <span>
#include <string>

#include "engine/eval/ply_reader.hpp"

namespace longstream::io {

using eval::PlyCloud;
using eval::read_ply;

// xyz: N*3 floats; rgb: N*3 bytes or empty (no colour properties). As the official
// writer, colours whose maximum is <= 1 are multiplied by 255. Written whole or not at
// all (atomic_file.hpp); a failed write is a WriteFailed.
void write_ply(const std::string& path, std::span<const float> xyz, std::span<const uint8_t> rgb);

}  // namespace longstream::io
