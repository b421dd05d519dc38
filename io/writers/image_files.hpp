#pragma once
// Image outputs: the exported model input (images/rgb, from
// preprocess::rgb8_from_model_input) and plasma depth previews (depth/dpt_plasma), as PNG
// through OpenCV.
#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace cv {
class Mat;
}

namespace longstream::io {

// Writes an 8-bit BGR (OpenCV's order) image as a PNG, whole or not at all: encoded in
// memory, written through an AtomicFile (a failed write is a WriteFailed).
void write_png(const std::string& path, const cv::Mat& bgr);

// Writes H x W x 3 RGB8 as a PNG (write_png).
void write_rgb_png(const std::string& path, std::span<const uint8_t> rgb, int height, int width);

// Min-max normalised plasma colouring like the official colorize_depth (non-finite
// values ignored for the range, drawn black); returns H x W x 3 RGB8.
std::vector<uint8_t> plasma_depth_preview(std::span<const float> depth, int height, int width);

}  // namespace longstream::io
