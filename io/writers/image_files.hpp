#pragma once
// Image outputs: the exported model input (images/rgb, from
// preprocess::rgb8_from_model_input) and plasma depth previews (depth/dpt_plasma), as PNG
// through OpenCV.
#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace longstream::io {

// Writes H x W x 3 RGB8 as a PNG. Throws on failure.
void write_rgb_png(const std::string& path, std::span<const uint8_t> rgb, int height, int width);

// Min-max normalised plasma colouring like the official colorize_depth (non-finite
// values ignored for the range, drawn black); returns H x W x 3 RGB8.
std::vector<uint8_t> plasma_depth_preview(std::span<const float> depth, int height, int width);

}  // namespace longstream::io
