#pragma once
// Reading the per-frame maps of a dataset evaluation: GT depth (OpenEXR), sky masks
// (8-bit images) and predicted depth (.npy). Each reader throws DatasetError naming the
// file when it is unreadable or not what it must be.
#include <string>

#include "engine/eval/eval_grid.hpp"

namespace longstream::cli {

// A 1-channel float map from an .exr, as cv::imread(IMREAD_ANYDEPTH) reads it (a
// 3-channel EXR becomes grey). Enables OpenCV's EXR codec (OPENCV_IO_ENABLE_OPENEXR),
// which Debian's OpenCV leaves off unless the variable is set before first use.
eval::Map2D<float> read_depth_exr(const std::string& path);

// A grey 8-bit map (cv::imread IMREAD_GRAYSCALE).
eval::Map2D<uint8_t> read_grey_mask(const std::string& path);

// A 2-D float32 (or float64) .npy array, as float32.
eval::Map2D<float> read_depth_npy(const std::string& path);

}  // namespace longstream::cli
