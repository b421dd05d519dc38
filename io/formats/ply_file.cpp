#include "io/formats/ply_file.hpp"

#include <algorithm>
#include <cstring>
#include <fstream>
#include <vector>
#include <stdexcept>

#include "io/formats/atomic_file.hpp"

namespace longstream::io {

void write_ply(const std::string& path, std::span<const float> xyz, std::span<const uint8_t> rgb) {
  if (xyz.size() % 3 != 0) throw std::invalid_argument("ply: xyz size is not a multiple of 3 (" + path + ")");
  const size_t n = xyz.size() / 3;
  const bool colour = !rgb.empty();
  if (colour && rgb.size() != xyz.size())
    throw std::invalid_argument("ply: " + std::to_string(rgb.size() / 3) + " colours for " + std::to_string(n) +
                                " points (" + path + ")");
  AtomicFile out(path);
  std::string header = "ply\nformat binary_little_endian 1.0\nelement vertex " + std::to_string(n) +
                       "\nproperty float x\nproperty float y\nproperty float z\n";
  if (colour) header += "property uchar red\nproperty uchar green\nproperty uchar blue\n";
  header += "end_header\n";
  out.write(header);
  const bool scale_up = colour && *std::max_element(rgb.begin(), rgb.end()) <= 1;
  const size_t record = colour ? 15 : 12;
  std::vector<char> buf;
  constexpr size_t kChunk = 65536;
  for (size_t start = 0; start < n; start += kChunk) {
    const size_t end = std::min(n, start + kChunk);
    buf.resize((end - start) * record);
    char* p = buf.data();
    for (size_t i = start; i < end; ++i) {
      std::memcpy(p, &xyz[3 * i], 12);
      p += 12;
      if (colour) {
        for (int c = 0; c < 3; ++c) *p++ = char(scale_up ? uint8_t(rgb[3 * i + c] * 255) : rgb[3 * i + c]);
      }
    }
    out.write(buf.data(), buf.size());
  }
  out.commit();
}

}  // namespace longstream::io
