#include "engine/preprocess/official_loader.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <string>

namespace longstream::preprocess {

namespace {

std::string size_text(int w, int h) { return std::to_string(w) + "x" + std::to_string(h); }

// Python's round(x * long_side / s): the int product divided as doubles (correctly
// rounded), then rounded half to even (nearbyint under the default rounding mode).
int python_round_ratio(int x, int long_side, int s) {
  const double q = static_cast<double>(static_cast<long long>(x) * long_side) / static_cast<double>(s);
  return static_cast<int>(std::nearbyint(q));
}

// The loader's snap: cx = W // 2, final = (2 * cx) // 14 * 14.
int snap_down(int side) { return (2 * (side / 2)) / kPatchSize * kPatchSize; }

}  // namespace

LoaderGeometry official_loader_geometry(int width, int height, int long_side) {
  if (width <= 0 || height <= 0) throw PreprocessError("invalid image size " + size_text(width, height));
  if (long_side < kPatchSize)
    throw PreprocessError("--size " + std::to_string(long_side) + " is smaller than one " +
                          std::to_string(kPatchSize) + "-pixel patch");
  LoaderGeometry g;
  g.source_width = width;
  g.source_height = height;
  const int s = std::max(width, height);
  g.long_side_filter = s > long_side ? ResampleFilter::Lanczos : ResampleFilter::Bicubic;
  g.long_side_width = python_round_ratio(width, long_side, s);
  g.long_side_height = python_round_ratio(height, long_side, s);
  g.long_side_resampled = g.long_side_width != width || g.long_side_height != height;

  g.square = g.long_side_width == g.long_side_height;
  g.final_width = snap_down(g.long_side_width);
  // Square: the official code sets the height to 3/4 of the width (and then fails in PIL
  // for size 518); we keep the image square, which is what the width rule gives.
  g.final_height = g.square ? g.final_width : snap_down(g.long_side_height);
  if (g.final_width < kPatchSize || g.final_height < kPatchSize)
    throw PreprocessError("image " + size_text(width, height) + " is too small: resized to " +
                          size_text(g.long_side_width, g.long_side_height) +
                          " it gives no full " + std::to_string(kPatchSize) +
                          "-pixel patch on one axis");
  g.final_resampled = g.final_width != g.long_side_width || g.final_height != g.long_side_height;
  return g;
}

RgbImage resize_long_side(const RgbImage& decoded, const LoaderGeometry& g) {
  if (decoded.width != g.source_width || decoded.height != g.source_height)
    throw PreprocessError("image is " + size_text(decoded.width, decoded.height) +
                          " but the geometry was computed for " + size_text(g.source_width, g.source_height));
  return pil_resize(decoded, g.long_side_width, g.long_side_height, g.long_side_filter);
}

RgbImage snap_to_patches(const RgbImage& img, const LoaderGeometry& g) {
  if (img.width != g.long_side_width || img.height != g.long_side_height)
    throw PreprocessError("image is " + size_text(img.width, img.height) +
                          " but stage 1 of the geometry gives " + size_text(g.long_side_width, g.long_side_height));
  return pil_resize(img, g.final_width, g.final_height, ResampleFilter::Lanczos);
}

RgbImage official_resize(const RgbImage& decoded, int long_side) {
  const LoaderGeometry g = official_loader_geometry(decoded.width, decoded.height, long_side);
  return snap_to_patches(resize_long_side(decoded, g), g);
}

float model_input_value(uint8_t x) {
  // Each step in float32, as torchvision's ToTensor + Normalize(0.5, 0.5) and then
  // LongStream's (x + 1) / 2 compute it. volatile keeps the compiler from folding.
  volatile float v0 = static_cast<float>(x) / 255.0f;
  volatile float v1 = (v0 - 0.5f) / 0.5f;
  volatile float v = (v1 + 1.0f) / 2.0f;
  return v;
}

void to_model_input_chw(const RgbImage& image, std::span<float> out) {
  const size_t plane = static_cast<size_t>(image.width) * image.height;
  if (out.size() != 3 * plane)
    throw PreprocessError("float buffer holds " + std::to_string(out.size()) + " values, image " +
                          size_text(image.width, image.height) + " needs " + std::to_string(3 * plane));
  static const std::array<float, 256> table = [] {
    std::array<float, 256> t{};
    for (int i = 0; i < 256; ++i) t[i] = model_input_value(static_cast<uint8_t>(i));
    return t;
  }();
  const uint8_t* px = image.pixels.data();
  for (size_t i = 0; i < plane; ++i, px += 3) {
    out[i] = table[px[0]];
    out[plane + i] = table[px[1]];
    out[2 * plane + i] = table[px[2]];
  }
}

std::vector<float> to_model_input_chw(const RgbImage& image) {
  std::vector<float> out(3 * static_cast<size_t>(image.width) * image.height);
  to_model_input_chw(image, out);
  return out;
}

}  // namespace longstream::preprocess
