// Convolutions, transposed convolutions and align-corners bilinear resizing.
#include <cmath>

#include "tests/reference/ops_reference.hpp"
#include "tests/reference/size_checks.hpp"

namespace longstream::reference {

using detail::require;
using detail::require_size;

FeatureMap conv2d(View in, MapShape in_shape, View weight, size_t out_channels,
                  size_t kernel_h, size_t kernel_w, View bias, size_t stride, size_t pad) {
  const size_t cin = in_shape.channels, h = in_shape.height, w = in_shape.width;
  require_size(in.size(), in_shape.numel(), "conv2d", "input");
  require_size(weight.size(), out_channels * cin * kernel_h * kernel_w, "conv2d", "weight");
  require(bias.empty() || bias.size() == out_channels, "conv2d", "bias must be empty or [Cout]");
  require(stride > 0, "conv2d", "stride must be positive");
  require(h + 2 * pad >= kernel_h && w + 2 * pad >= kernel_w, "conv2d", "kernel larger than padded input");
  const size_t oh = (h + 2 * pad - kernel_h) / stride + 1;
  const size_t ow = (w + 2 * pad - kernel_w) / stride + 1;
  FeatureMap out{Tensor(out_channels * oh * ow), {out_channels, oh, ow}};
  for (size_t o = 0; o < out_channels; ++o) {
    for (size_t y = 0; y < oh; ++y) {
      for (size_t x = 0; x < ow; ++x) {
        double sum = bias.empty() ? 0.0 : double(bias[o]);
        for (size_t c = 0; c < cin; ++c) {
          for (size_t ky = 0; ky < kernel_h; ++ky) {
            // Input row y·stride + ky − pad, skipped when it falls in the zero padding.
            const ptrdiff_t iy = ptrdiff_t(y * stride + ky) - ptrdiff_t(pad);
            if (iy < 0 || iy >= ptrdiff_t(h)) continue;
            for (size_t kx = 0; kx < kernel_w; ++kx) {
              const ptrdiff_t ix = ptrdiff_t(x * stride + kx) - ptrdiff_t(pad);
              if (ix < 0 || ix >= ptrdiff_t(w)) continue;
              sum += double(in[(c * h + size_t(iy)) * w + size_t(ix)]) *
                     weight[((o * cin + c) * kernel_h + ky) * kernel_w + kx];
            }
          }
        }
        out.data[(o * oh + y) * ow + x] = float(sum);
      }
    }
  }
  return out;
}

FeatureMap conv_transpose2d(View in, MapShape in_shape, View weight, size_t out_channels,
                            size_t kernel, View bias, size_t stride) {
  const size_t cin = in_shape.channels, h = in_shape.height, w = in_shape.width;
  require_size(in.size(), in_shape.numel(), "conv_transpose2d", "input");
  require_size(weight.size(), cin * out_channels * kernel * kernel, "conv_transpose2d", "weight");
  require(bias.empty() || bias.size() == out_channels, "conv_transpose2d", "bias must be empty or [Cout]");
  require(stride > 0 && kernel > 0 && h > 0 && w > 0, "conv_transpose2d", "sizes must be positive");
  const size_t oh = (h - 1) * stride + kernel, ow = (w - 1) * stride + kernel;
  std::vector<double> acc(out_channels * oh * ow, 0.0);
  for (size_t o = 0; o < out_channels; ++o)
    for (size_t i = 0; i < oh * ow; ++i) acc[o * oh * ow + i] = bias.empty() ? 0.0 : double(bias[o]);
  // Scatter every input pixel through the kernel.
  for (size_t c = 0; c < cin; ++c)
    for (size_t i = 0; i < h; ++i)
      for (size_t j = 0; j < w; ++j) {
        const double value = in[(c * h + i) * w + j];
        for (size_t o = 0; o < out_channels; ++o)
          for (size_t a = 0; a < kernel; ++a)
            for (size_t b = 0; b < kernel; ++b)
              acc[(o * oh + i * stride + a) * ow + j * stride + b] +=
                  value * weight[((c * out_channels + o) * kernel + a) * kernel + b];
      }
  FeatureMap out{Tensor(acc.size()), {out_channels, oh, ow}};
  for (size_t i = 0; i < acc.size(); ++i) out.data[i] = float(acc[i]);
  return out;
}

namespace {

// Source index pair and the weight of the upper one for one output coordinate.
struct Tap {
  size_t lo, hi;
  double frac;
};

std::vector<Tap> align_corner_taps(size_t in, size_t out) {
  std::vector<Tap> taps(out);
  const double ratio = out > 1 ? double(in - 1) / double(out - 1) : 0.0;
  for (size_t d = 0; d < out; ++d) {
    const double src = double(d) * ratio;
    size_t lo = size_t(src);
    if (lo > in - 1) lo = in - 1;
    const size_t hi = lo + 1 < in ? lo + 1 : lo;
    taps[d] = {lo, hi, src - double(lo)};
  }
  return taps;
}

}  // namespace

FeatureMap bilinear_align_corners(View in, MapShape in_shape, size_t out_h, size_t out_w) {
  const size_t c = in_shape.channels, h = in_shape.height, w = in_shape.width;
  require_size(in.size(), in_shape.numel(), "bilinear_align_corners", "input");
  require(h > 0 && w > 0 && out_h > 0 && out_w > 0, "bilinear_align_corners", "sizes must be positive");
  const std::vector<Tap> ty = align_corner_taps(h, out_h), tx = align_corner_taps(w, out_w);
  FeatureMap out{Tensor(c * out_h * out_w), {c, out_h, out_w}};
  for (size_t ch = 0; ch < c; ++ch) {
    const float* plane = &in[ch * h * w];
    for (size_t y = 0; y < out_h; ++y) {
      const Tap& a = ty[y];
      for (size_t x = 0; x < out_w; ++x) {
        const Tap& b = tx[x];
        const double top = plane[a.lo * w + b.lo] * (1 - b.frac) + plane[a.lo * w + b.hi] * b.frac;
        const double bottom = plane[a.hi * w + b.lo] * (1 - b.frac) + plane[a.hi * w + b.hi] * b.frac;
        out.data[(ch * out_h + y) * out_w + x] = float(top * (1 - a.frac) + bottom * a.frac);
      }
    }
  }
  return out;
}

}  // namespace longstream::reference
