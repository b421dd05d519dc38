#include "engine/preprocess/model_input_rgb8.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace longstream::preprocess {

std::vector<uint8_t> rgb8_from_model_input(std::span<const float> chw, int height, int width) {
  const size_t plane = size_t(height) * size_t(width);
  if (height < 0 || width < 0 || chw.size() != 3 * plane)
    throw std::invalid_argument("rgb8_from_model_input: " + std::to_string(chw.size()) + " values, expected " +
                                std::to_string(3 * plane));
  std::vector<uint8_t> out(3 * plane);
  for (size_t p = 0; p < plane; ++p)
    for (int c = 0; c < 3; ++c) {
      const float v = std::clamp(chw[c * plane + p], 0.0f, 1.0f) * 255.0f;
      out[3 * p + c] = static_cast<uint8_t>(v);  // truncation, as astype(uint8)
    }
  return out;
}

}  // namespace longstream::preprocess
