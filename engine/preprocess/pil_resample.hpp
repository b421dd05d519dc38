#pragma once
// Bit-exact re-implementation of Pillow 9.4's 8-bit separable resampling
// (Image.resize with LANCZOS or BICUBIC on an RGB image, whole-image box).
//
// Spec: ../shared/docs/longstream-model.md section 2.6. A horizontal pass runs first,
// then a vertical pass on its uint8 result; a pass is skipped when that dimension
// does not change, and an unchanged size returns a plain copy. Each axis uses
// double-precision filter weights, normalised to sum 1, then rounded to fixed point
// with 22 fractional bits; each output is clamp((2^21 + sum k*x) >> 22, 0, 255).
#include <cstdint>
#include <vector>

#include "engine/preprocess/rgb_image.hpp"

namespace longstream::preprocess {

enum class ResampleFilter { Bicubic, Lanczos };

// "BICUBIC" / "LANCZOS", the names Pillow and the golden metadata use.
const char* filter_name(ResampleFilter filter);

// The fixed-point weights of one axis, laid out as Pillow lays them out.
struct AxisKernel {
  int in_size = 0;
  int out_size = 0;
  int taps = 0;                  // row stride of `weights` (Pillow's ksize)
  std::vector<int> first;        // first input index of each output
  std::vector<int> count;        // inputs used by each output
  std::vector<int32_t> weights;  // out_size * taps, 22 fractional bits, unused taps 0
};

// Weights for resampling `in_size` samples to `out_size` (both > 0).
AxisKernel pil_axis_kernel(int in_size, int out_size, ResampleFilter filter);

// Resizes `src` to out_width x out_height (both > 0) as Pillow's Image.resize does.
// Throws PreprocessError for an empty source or a non-positive target size.
RgbImage pil_resize(const RgbImage& src, int out_width, int out_height, ResampleFilter filter);

}  // namespace longstream::preprocess
