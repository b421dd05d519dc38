#pragma once
// Reading NumPy .npy arrays (format versions 1.0-3.0), little-endian float32 or float64,
// C order: the predicted depth maps and point clouds the evaluation reads. The writer is
// the io layer's (io/formats/npy_file.hpp).
#include <cstdint>
#include <string>
#include <vector>

namespace longstream::eval {

struct NpyArray {
  std::string descr;             // e.g. "<f4"
  std::vector<int64_t> shape;
  std::vector<double> values;    // converted from '<f4' or '<f8'
};

// Reads a float32 or float64 array; anything else, or any I/O problem, is a
// std::runtime_error naming the file.
NpyArray read_npy(const std::string& path);

}  // namespace longstream::eval
