#pragma once
// The official export of the model input as 8-bit RGB (spec 10.7), what images/rgb and the
// public API's FrameResult::rgb hold.
#include <cstdint>
#include <span>
#include <vector>

namespace longstream::preprocess {

// Clip to [0, 1], times 255 in float32, truncate. chw: 3 x H x W planar floats -> H x W x 3
// interleaved RGB8. Throws std::invalid_argument when chw is not 3 * H * W values.
std::vector<uint8_t> rgb8_from_model_input(std::span<const float> chw, int height, int width);

}  // namespace longstream::preprocess
