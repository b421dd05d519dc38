#include "engine/preprocess/rgb_image.hpp"

#include <limits>
#include <string>

namespace longstream::preprocess {

RgbImage::RgbImage(int w, int h) : width(w), height(h) {
  if (w < 0 || h < 0)
    throw PreprocessError("invalid image size " + std::to_string(w) + "x" + std::to_string(h));
  // Keep every byte offset representable and allocations sane (2^31 bytes is far beyond
  // any camera frame).
  const size_t bytes = static_cast<size_t>(w) * static_cast<size_t>(h) * 3;
  if (bytes > static_cast<size_t>(std::numeric_limits<int32_t>::max()))
    throw PreprocessError("image " + std::to_string(w) + "x" + std::to_string(h) +
                          " is too large");
  pixels.assign(bytes, 0);
}

}  // namespace longstream::preprocess
