#pragma once
// Decoding image files (and video frames) into the engine's RGB8 image the way the
// official loader's PIL.Image.open + exif_transpose + convert("RGB") would:
//  - EXIF orientation applied (OpenCV does it for every flag set except UNCHANGED);
//  - grayscale replicated to R = G = B; alpha dropped without compositing;
//  - 16-bit: colour images keep the high byte (Pillow unpacks RGB;16B that way),
//    16-bit grayscale is clamped to 0..255 (Pillow opens it as mode I, and I -> RGB
//    clamps), so a typical 16-bit grey PNG comes out almost white, as in the official code.
// See docs/preprocessing.md.
#include <opencv2/core/mat.hpp>
#include <stdexcept>
#include <string>

#include "engine/preprocess/rgb_image.hpp"

namespace longstream::io {

// A file that cannot be read or decoded. The message names the file.
class ImageDecodeError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Reads and decodes `path`. Throws ImageDecodeError for a missing or unreadable file,
// an unknown format, a corrupt or truncated image (truncated JPEGs included: libjpeg
// would pad them with grey silently; Pillow refuses them and so do we).
preprocess::RgbImage decode_image_file(const std::string& path);

// Converts an OpenCV image (1, 3 or 4 channels, BGR order, 8 or 16 bit) with the rules
// above. `label` names the source in error messages.
preprocess::RgbImage rgb_from_mat(const cv::Mat& mat, const std::string& label);

}  // namespace longstream::io
