// Linear layer and the small row/elementwise ops.
#include <cmath>

#include "tests/reference/ops_reference.hpp"
#include "tests/reference/size_checks.hpp"

namespace longstream::reference {

using detail::require;
using detail::require_size;

Tensor linear(View x, View weight, View bias, size_t rows, size_t in_features,
              size_t out_features) {
  require_size(x.size(), rows * in_features, "linear", "x");
  require_size(weight.size(), out_features * in_features, "linear", "weight");
  require(bias.empty() || bias.size() == out_features, "linear", "bias must be empty or [N]");
  Tensor y(rows * out_features);
  for (size_t m = 0; m < rows; ++m) {
    const float* xr = &x[m * in_features];
    for (size_t n = 0; n < out_features; ++n) {
      const float* wr = &weight[n * in_features];
      double sum = bias.empty() ? 0.0 : double(bias[n]);
      for (size_t k = 0; k < in_features; ++k) sum += double(xr[k]) * double(wr[k]);
      y[m * out_features + n] = float(sum);
    }
  }
  return y;
}

Tensor add(View a, View b) {
  require_size(b.size(), a.size(), "add", "b");
  Tensor y(a.size());
  for (size_t i = 0; i < a.size(); ++i) y[i] = a[i] + b[i];
  return y;
}

Tensor mul(View a, View b) {
  require_size(b.size(), a.size(), "mul", "b");
  Tensor y(a.size());
  for (size_t i = 0; i < a.size(); ++i) y[i] = a[i] * b[i];
  return y;
}

Tensor concat_rows(std::span<const View> parts, size_t cols) {
  require(cols > 0, "concat_rows", "cols must be positive");
  Tensor y;
  for (const View& part : parts) {
    require(part.size() % cols == 0, "concat_rows", "a part is not a whole number of rows");
    y.insert(y.end(), part.begin(), part.end());
  }
  return y;
}

Tensor slice_rows(View x, size_t cols, size_t row_begin, size_t row_count) {
  require(cols > 0 && x.size() % cols == 0, "slice_rows", "x is not a whole number of rows");
  require(row_begin + row_count <= x.size() / cols, "slice_rows", "rows out of range");
  auto first = x.begin() + ptrdiff_t(row_begin * cols);
  return Tensor(first, first + ptrdiff_t(row_count * cols));
}

Tensor layer_scale_residual(View x, View gamma, View y, size_t rows, size_t channels) {
  require_size(x.size(), rows * channels, "layer_scale_residual", "x");
  require_size(y.size(), rows * channels, "layer_scale_residual", "y");
  require_size(gamma.size(), channels, "layer_scale_residual", "gamma");
  Tensor out(x.size());
  for (size_t i = 0; i < x.size(); ++i) out[i] = float(double(x[i]) + double(gamma[i % channels]) * y[i]);
  return out;
}

Tensor channel_affine(View x, size_t channels, size_t plane, View scale, View shift) {
  require_size(x.size(), channels * plane, "channel_affine", "x");
  require_size(scale.size(), channels, "channel_affine", "scale");
  require_size(shift.size(), channels, "channel_affine", "shift");
  Tensor y(x.size());
  for (size_t c = 0; c < channels; ++c)
    for (size_t p = 0; p < plane; ++p)
      y[c * plane + p] = float(double(x[c * plane + p]) * scale[c] + shift[c]);
  return y;
}

Tensor channel_normalize(View x, size_t channels, size_t plane, View mean, View stddev) {
  require_size(x.size(), channels * plane, "channel_normalize", "x");
  require_size(mean.size(), channels, "channel_normalize", "mean");
  require_size(stddev.size(), channels, "channel_normalize", "stddev");
  Tensor y(x.size());
  for (size_t c = 0; c < channels; ++c)
    for (size_t p = 0; p < plane; ++p) y[c * plane + p] = (x[c * plane + p] - mean[c]) / stddev[c];
  return y;
}

Tensor mean_over_frames(View x, size_t frames, size_t per_frame) {
  require(frames > 0, "mean_over_frames", "frames must be positive");
  require_size(x.size(), frames * per_frame, "mean_over_frames", "x");
  Tensor y(per_frame);
  for (size_t i = 0; i < per_frame; ++i) {
    double sum = 0;
    for (size_t f = 0; f < frames; ++f) sum += x[f * per_frame + i];
    y[i] = float(sum / double(frames));
  }
  return y;
}

}  // namespace longstream::reference
