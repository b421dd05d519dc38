#pragma once
// An 8-bit RGB image: row-major, interleaved R,G,B, no padding between rows.
// The common currency between decoding (cli/), resampling and the float conversion.
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <vector>

namespace longstream::preprocess {

// Bad preprocessing input (sizes, parameters). The message is one line for the user.
class PreprocessError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct RgbImage {
  int width = 0;
  int height = 0;
  std::vector<uint8_t> pixels;  // width * height * 3 bytes

  RgbImage() = default;
  // A black image; throws PreprocessError for negative or overflowing sizes.
  RgbImage(int width, int height);

  bool empty() const { return width == 0 || height == 0; }
  size_t row_bytes() const { return static_cast<size_t>(width) * 3; }
  uint8_t* row(int y) { return pixels.data() + static_cast<size_t>(y) * row_bytes(); }
  const uint8_t* row(int y) const { return pixels.data() + static_cast<size_t>(y) * row_bytes(); }
  uint8_t* at(int x, int y) { return row(y) + static_cast<size_t>(x) * 3; }
  const uint8_t* at(int x, int y) const { return row(y) + static_cast<size_t>(x) * 3; }

  bool operator==(const RgbImage&) const = default;
};

}  // namespace longstream::preprocess
