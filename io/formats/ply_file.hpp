#pragma once
// Binary little-endian PLY point clouds in the official layout (spec section 10.7):
// header ply / format binary_little_endian 1.0 / element vertex N / property float
// x, y, z / [property uchar red, green, blue] / end_header, then packed records
// (3 x f32 LE [+ 3 x u8]: 15 bytes with colour).
#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace longstream::io {

// xyz: N*3 floats; rgb: N*3 bytes or empty (no colour properties). As the official
// writer, colours whose maximum is <= 1 are multiplied by 255. Written whole or not at
// all (atomic_file.hpp); a failed write is a WriteFailed.
void write_ply(const std::string& path, std::span<const float> xyz, std::span<const uint8_t> rgb);

struct PlyCloud {
  std::vector<float> xyz;    // N*3
  std::vector<uint8_t> rgb;  // N*3, empty without colour
  size_t size() const { return xyz.size() / 3; }
};

// Reads binary little-endian vertex clouds with float/double x, y, z and optional
// uchar colours (other vertex properties of those types are skipped).
PlyCloud read_ply(const std::string& path);

}  // namespace longstream::io
