#pragma once
// Binary PPM (P6, 8 bits per channel): the simplest RGB8 file, so the example needs no
// image library.
#include <cstdint>
#include <string>
#include <vector>

struct PpmImage {
  int width = 0, height = 0;
  std::vector<uint8_t> rgb;  // width * height * 3, rows top to bottom
};

// Throws std::runtime_error naming the file on anything but a P6 file with maxval 255.
PpmImage read_ppm(const std::string& path);
