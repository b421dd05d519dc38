#include "engine/preprocess/pil_resample.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

namespace longstream::preprocess {

namespace {

constexpr int kPrecisionBits = 22;  // Pillow: 32 - 8 (result) - 2 (overflow headroom)

// Keys cubic convolution with a = -0.5 (Pillow's bicubic_filter).
double bicubic_kernel(double x) {
  constexpr double a = -0.5;
  if (x < 0.0) x = -x;
  if (x < 1.0) return ((a + 2.0) * x - (a + 3.0)) * x * x + 1;
  if (x < 2.0) return (((x - 5) * x + 8) * x - 4) * a;
  return 0.0;
}

double sinc(double x) {
  if (x == 0.0) return 1.0;
  x = x * std::numbers::pi;
  return std::sin(x) / x;
}

// Three-lobe Lanczos, with Pillow's half-open support [-3, 3).
double lanczos_kernel(double x) {
  if (-3.0 <= x && x < 3.0) return sinc(x) * sinc(x / 3);
  return 0.0;
}

struct FilterDef {
  double (*kernel)(double);
  double support;
};

FilterDef filter_def(ResampleFilter filter) {
  switch (filter) {
    case ResampleFilter::Bicubic:
      return {bicubic_kernel, 2.0};
    case ResampleFilter::Lanczos:
      return {lanczos_kernel, 3.0};
  }
  throw PreprocessError("unknown resampling filter");
}

uint8_t clip8(int32_t acc) {
  // Arithmetic shift, i.e. floor division by 2^22, then the clamp Pillow's lookup does.
  return static_cast<uint8_t>(std::clamp(acc >> kPrecisionBits, 0, 255));
}

// Horizontal pass: every row of `src`, width in_w -> kernel.out_size.
RgbImage resample_rows(const RgbImage& src, const AxisKernel& k) {
  RgbImage out(k.out_size, src.height);
  for (int y = 0; y < src.height; ++y) {
    const uint8_t* in = src.row(y);
    uint8_t* dst = out.row(y);
    for (int xx = 0; xx < k.out_size; ++xx) {
      const int32_t* w = &k.weights[static_cast<size_t>(xx) * k.taps];
      const uint8_t* p = in + static_cast<size_t>(k.first[xx]) * 3;
      int32_t r = 1 << (kPrecisionBits - 1), g = r, b = r;
      for (int t = 0; t < k.count[xx]; ++t, p += 3) {
        r += p[0] * w[t];
        g += p[1] * w[t];
        b += p[2] * w[t];
      }
      dst[xx * 3 + 0] = clip8(r);
      dst[xx * 3 + 1] = clip8(g);
      dst[xx * 3 + 2] = clip8(b);
    }
  }
  return out;
}

// Vertical pass: height src.height -> kernel.out_size. Integer sums are exact, so
// accumulating a whole row per tap gives the same result as Pillow's per-pixel loop.
RgbImage resample_columns(const RgbImage& src, const AxisKernel& k) {
  RgbImage out(src.width, k.out_size);
  const size_t n = src.row_bytes();
  std::vector<int32_t> acc(n);
  for (int yy = 0; yy < k.out_size; ++yy) {
    std::fill(acc.begin(), acc.end(), 1 << (kPrecisionBits - 1));
    const int32_t* w = &k.weights[static_cast<size_t>(yy) * k.taps];
    for (int t = 0; t < k.count[yy]; ++t) {
      const uint8_t* in = src.row(k.first[yy] + t);
      const int32_t wt = w[t];
      for (size_t i = 0; i < n; ++i) acc[i] += in[i] * wt;
    }
    uint8_t* dst = out.row(yy);
    for (size_t i = 0; i < n; ++i) dst[i] = clip8(acc[i]);
  }
  return out;
}

}  // namespace

const char* filter_name(ResampleFilter filter) {
  switch (filter) {
    case ResampleFilter::Bicubic:
      return "BICUBIC";
    case ResampleFilter::Lanczos:
      return "LANCZOS";
  }
  return "?";
}

AxisKernel pil_axis_kernel(int in_size, int out_size, ResampleFilter filter) {
  if (in_size <= 0 || out_size <= 0)
    throw PreprocessError("cannot resample " + std::to_string(in_size) + " samples to " +
                          std::to_string(out_size));
  const FilterDef def = filter_def(filter);
  // The order of every floating-point operation below follows Pillow's
  // precompute_coeffs; changing it can move a weight across a rounding boundary.
  const double scale = static_cast<double>(in_size) / out_size;
  const double filterscale = std::max(scale, 1.0);
  const double support = def.support * filterscale;
  const double inv_filterscale = 1.0 / filterscale;

  AxisKernel k;
  k.in_size = in_size;
  k.out_size = out_size;
  k.taps = static_cast<int>(std::ceil(support)) * 2 + 1;
  k.first.resize(out_size);
  k.count.resize(out_size);
  k.weights.assign(static_cast<size_t>(out_size) * k.taps, 0);

  std::vector<double> w(k.taps);
  for (int xx = 0; xx < out_size; ++xx) {
    const double center = (xx + 0.5) * scale;
    const int xmin = std::max(static_cast<int>(center - support + 0.5), 0);
    const int xmax = std::min(static_cast<int>(center + support + 0.5), in_size);
    const int n = xmax - xmin;
    double sum = 0.0;
    for (int x = 0; x < n; ++x) {
      w[x] = def.kernel((x + xmin - center + 0.5) * inv_filterscale);
      sum += w[x];
    }
    int32_t* dst = &k.weights[static_cast<size_t>(xx) * k.taps];
    for (int x = 0; x < n; ++x) {
      const double v = sum != 0.0 ? w[x] / sum : w[x];
      const double scaled = v * (1 << kPrecisionBits);
      dst[x] = static_cast<int32_t>(v < 0 ? -0.5 + scaled : 0.5 + scaled);
    }
    k.first[xx] = xmin;
    k.count[xx] = std::max(n, 0);
  }
  return k;
}

RgbImage pil_resize(const RgbImage& src, int out_width, int out_height, ResampleFilter filter) {
  if (src.empty()) throw PreprocessError("cannot resize an empty image");
  if (out_width <= 0 || out_height <= 0)
    throw PreprocessError("invalid resize target " + std::to_string(out_width) + "x" +
                          std::to_string(out_height));
  if (out_width == src.width && out_height == src.height) return src;  // Pillow copies
  RgbImage current;
  const RgbImage* in = &src;
  if (out_width != src.width) {
    current = resample_rows(src, pil_axis_kernel(src.width, out_width, filter));
    in = &current;
  }
  if (out_height != src.height) return resample_columns(*in, pil_axis_kernel(src.height, out_height, filter));
  return current;
}

}  // namespace longstream::preprocess
