#include "engine/tables/pos_embed_resize.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>

namespace longstream::tables {

namespace {

// Keys cubic, a = −0.5, as PyTorch's antialias kernel evaluates it: the |x| < 1 branch in
// double (its constants are double literals), the |x| ≥ 1 branch in float32 with both
// multiply-adds fused, as the reference torch build compiled it (unfused, five times as
// many golden values differ).
float keys_cubic(float x) {
  if (x < 0.0f) x = -x;
  if (x < 1.0f) {
    const double xd = x;
    return float((1.5 * xd - 2.5) * xd * xd + 1.0);
  }
  if (x < 2.0f) {
    const float t = std::fma(std::fma(x - 5.0f, x, 8.0f), x, -4.0f);
    return float(double(t) * -0.5);
  }
  return 0.0f;
}

}  // namespace

ResampleAxis antialiased_bicubic_axis(size_t in_size, size_t out_size) {
  if (in_size == 0 || out_size == 0)
    throw std::invalid_argument("antialiased bicubic resize: sizes must be positive");
  ResampleAxis axis;
  axis.in_size = in_size;
  axis.out_size = out_size;
  // Every quantity below has PyTorch's type: float32 unless a double literal promotes.
  const float scale = float(in_size) / float(out_size);
  const float support = scale >= 1.0f ? float(2.0 * double(scale)) : 2.0f;
  const float invscale = scale >= 1.0f ? float(1.0 / double(scale)) : 1.0f;
  axis.max_taps = size_t(std::ceil(support)) * 2 + 1;
  axis.weights.assign(out_size * axis.max_taps, 0.0f);
  const auto in = int64_t(in_size);
  for (size_t i = 0; i < out_size; ++i) {
    const float center = float(double(scale) * (double(i) + 0.5));
    const int64_t lo = std::max<int64_t>(int64_t(double(center - support) + 0.5), 0);
    const int64_t hi = std::min<int64_t>(int64_t(double(center + support) + 0.5), in);
    float* w = &axis.weights[i * axis.max_taps];
    float total = 0.0f;
    for (int64_t j = 0; j < hi - lo; ++j) {
      const float offset = float(j + lo) - center;
      w[j] = keys_cubic(float((double(offset) + 0.5) * double(invscale)));
      total += w[j];
    }
    for (int64_t j = 0; j < hi - lo; ++j)
      if (total != 0.0f) w[j] /= total;
    axis.first.push_back(size_t(lo));
    axis.count.push_back(size_t(hi - lo));
  }
  return axis;
}

namespace {

// One float32 pass: out[o] = Σ_j w_j·in[first + j], summed in order and not fused (the
// golden table rules fusion out here; this project compiles in ISO mode, so the compiler
// does not contract it either).
void resample_line(const float* src, size_t src_stride, float* dst, size_t dst_stride,
                   const ResampleAxis& axis) {
  for (size_t o = 0; o < axis.out_size; ++o) {
    const float* w = &axis.weights[o * axis.max_taps];
    const float* s = src + axis.first[o] * src_stride;
    float sum = s[0] * w[0];
    for (size_t j = 1; j < axis.count[o]; ++j) sum += s[j * src_stride] * w[j];
    dst[o * dst_stride] = sum;
  }
}

}  // namespace

std::vector<float> resize_grid_bicubic_aa(std::span<const float> grid, size_t in_rows,
                                          size_t in_cols, size_t channels, size_t out_rows,
                                          size_t out_cols) {
  if (grid.size() != in_rows * in_cols * channels)
    throw std::invalid_argument("antialiased bicubic resize: grid has " + std::to_string(grid.size()) +
                                " values, expected " + std::to_string(in_rows * in_cols * channels));
  const ResampleAxis cols = antialiased_bicubic_axis(in_cols, out_cols);
  const ResampleAxis rows = antialiased_bicubic_axis(in_rows, out_rows);
  // Pass 1 along the columns: [in_rows, out_cols, channels].
  std::vector<float> tmp(in_rows * out_cols * channels);
  for (size_t r = 0; r < in_rows; ++r)
    for (size_t ch = 0; ch < channels; ++ch)
      resample_line(&grid[r * in_cols * channels + ch], channels, &tmp[r * out_cols * channels + ch],
                    channels, cols);
  // Pass 2 along the rows: [out_rows, out_cols, channels].
  std::vector<float> out(out_rows * out_cols * channels);
  for (size_t c = 0; c < out_cols; ++c)
    for (size_t ch = 0; ch < channels; ++ch)
      resample_line(&tmp[c * channels + ch], out_cols * channels, &out[c * channels + ch],
                    out_cols * channels, rows);
  return out;
}

std::vector<float> interpolate_pos_embed(std::span<const float> pos_embed, size_t grid_size,
                                         size_t channels, size_t patch_rows, size_t patch_cols) {
  const size_t expected = (1 + grid_size * grid_size) * channels;
  if (pos_embed.size() != expected)
    throw std::invalid_argument("interpolate_pos_embed: table has " + std::to_string(pos_embed.size()) +
                                " values, expected (1 + " + std::to_string(grid_size) + "^2) x " +
                                std::to_string(channels));
  if (patch_rows == 0 || patch_cols == 0)
    throw std::invalid_argument("interpolate_pos_embed: patch grid must be non-empty");
  if (patch_rows == grid_size && patch_cols == grid_size)
    return {pos_embed.begin(), pos_embed.end()};
  std::vector<float> out(pos_embed.begin(), pos_embed.begin() + ptrdiff_t(channels));  // cls entry
  const std::vector<float> resized = resize_grid_bicubic_aa(
      pos_embed.subspan(channels), grid_size, grid_size, channels, patch_rows, patch_cols);
  out.insert(out.end(), resized.begin(), resized.end());
  return out;
}

}  // namespace longstream::tables
