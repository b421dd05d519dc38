#pragma once
// Reading binary little-endian PLY vertex clouds: the merged clouds of a run folder and
// ground-truth clouds. The writer is the io layer's (io/formats/ply_file.hpp).
#include <cstdint>
#include <string>
#include <vector>

namespace longstream::eval {

struct PlyCloud {
  std::vector<float> xyz;    // N*3
  std::vector<uint8_t> rgb;  // N*3, empty without colour
  size_t size() const { return xyz.size() / 3; }
};

// Reads binary little-endian vertex clouds with float/double x, y, z and optional
// uchar colours (other vertex properties of those types are skipped). Any problem is a
// std::runtime_error naming the file.
PlyCloud read_ply(const std::string& path);

}  // namespace longstream::eval
