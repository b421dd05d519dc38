#pragma once
// The official LongStream loader's geometry and pixel pipeline (dust3r's
// load_images_for_eval with crop = false, patch size 14), applied to a decoded,
// EXIF-oriented RGB8 image. Spec: ../shared/docs/longstream-model.md section 2.
//
//   LoaderGeometry g = official_loader_geometry(1241, 376);        // 518x157 -> 518x154
//   RgbImage final_rgb = official_resize(decoded);                 // both resizes
//   std::vector<float> chw = to_model_input_chw(final_rgb);        // [3, H, W] in [0, 1]
#include <span>
#include <vector>

#include "engine/preprocess/pil_resample.hpp"
#include "engine/preprocess/rgb_image.hpp"

namespace longstream::preprocess {

constexpr int kDefaultLongSide = 518;
constexpr int kPatchSize = 14;

struct LoaderGeometry {
  int source_width = 0;  // decoded, oriented size
  int source_height = 0;
  // Stage 1: long side -> `long_side`, Python round-half-even of the double product.
  int long_side_width = 0;
  int long_side_height = 0;
  ResampleFilter long_side_filter = ResampleFilter::Bicubic;  // LANCZOS iff shrinking
  bool long_side_resampled = false;                           // false: size unchanged
  // Stage 2: both sides snapped down to multiples of 14 by a LANCZOS squash.
  int final_width = 0;
  int final_height = 0;
  bool final_resampled = false;
  // True when stage 1 gave a square image, which the official loader rejects; this
  // implementation snaps both sides with the width rule instead (docs/preprocessing.md).
  bool square = false;

  int patches_x() const { return final_width / kPatchSize; }
  int patches_y() const { return final_height / kPatchSize; }
};

// Sizes and filters for a source of width x height. Throws PreprocessError for a
// non-positive size, a `long_side` below 14, or a source too small (or too thin) to
// give at least one 14-pixel patch on each axis.
LoaderGeometry official_loader_geometry(int width, int height, int long_side = kDefaultLongSide);

// Stage 1 alone (the golden `resized_long_side_u8`).
RgbImage resize_long_side(const RgbImage& decoded, const LoaderGeometry& geometry);
// Stage 2 alone (the golden `resized_final_u8`), from the stage-1 image.
RgbImage snap_to_patches(const RgbImage& long_side_image, const LoaderGeometry& geometry);
// Both stages: the final RGB8 model input.
RgbImage official_resize(const RgbImage& decoded, int long_side = kDefaultLongSide);

// The loader's float conversion, in float32 and in this order, per channel value x:
// ((x / 255 - 0.5) / 0.5 + 1) / 2. It differs from x / 255 by an ulp for some x, so the
// order matters for bit equality. Output is planar [3, H, W], channels R, G, B.
float model_input_value(uint8_t x);
void to_model_input_chw(const RgbImage& image, std::span<float> out);  // out.size() == 3*H*W
std::vector<float> to_model_input_chw(const RgbImage& image);

}  // namespace longstream::preprocess
