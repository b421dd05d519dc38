#pragma once
// Image outputs: the exported model input (images/rgb) and plasma depth previews
// (depth/dpt_plasma), as PNG through OpenCV.
#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace longstream::cli {

// The official export of the model input (spec 10.7): clip to [0, 1], times 255 in
// float32, truncate. chw: 3 x H x W planar floats -> H x W x 3 interleaved RGB8.
std::vector<uint8_t> rgb8_from_model_input(std::span<const float> chw, int height, int width);

// Writes H x W x 3 RGB8 as a PNG. Throws on failure.
void write_rgb_png(const std::string& path, std::span<const uint8_t> rgb, int height, int width);

// Min-max normalised plasma colouring like the official colorize_depth (non-finite
// values ignored for the range, drawn black); returns H x W x 3 RGB8.
std::vector<uint8_t> plasma_depth_preview(std::span<const float> depth, int height, int width);

}  // namespace longstream::cli
