// LayerNorm, the per-head QK-norm and AdaLN modulation.
#include <cmath>

#include "tests/reference/ops_reference.hpp"
#include "tests/reference/size_checks.hpp"

namespace longstream::reference {

using detail::require;
using detail::require_size;

namespace {

// Normalises `count` values at `in` (two-pass mean/variance in double) into `out`.
void normalize_row(const float* in, float* out, size_t count, View gamma, View beta, float eps) {
  double mean = 0;
  for (size_t i = 0; i < count; ++i) mean += in[i];
  mean /= double(count);
  double var = 0;
  for (size_t i = 0; i < count; ++i) var += (in[i] - mean) * (in[i] - mean);
  var /= double(count);
  const double inv = 1.0 / std::sqrt(var + double(eps));
  for (size_t i = 0; i < count; ++i) {
    double v = (in[i] - mean) * inv;
    if (!gamma.empty()) v = v * gamma[i] + beta[i];
    out[i] = float(v);
  }
}

void check_affine(View gamma, View beta, size_t channels, const char* op) {
  require(gamma.size() == beta.size(), op, "gamma and beta must both be given or both empty");
  require(gamma.empty() || gamma.size() == channels, op, "gamma/beta must have one value per channel");
}

}  // namespace

Tensor layer_norm(View x, size_t rows, size_t channels, View gamma, View beta, float eps) {
  require(channels > 0, "layer_norm", "channels must be positive");
  require_size(x.size(), rows * channels, "layer_norm", "x");
  check_affine(gamma, beta, channels, "layer_norm");
  Tensor y(x.size());
  for (size_t r = 0; r < rows; ++r)
    normalize_row(&x[r * channels], &y[r * channels], channels, gamma, beta, eps);
  return y;
}

Tensor head_layer_norm(View x, size_t tokens, size_t heads, size_t head_dim, View gamma,
                       View beta, float eps) {
  require_size(x.size(), tokens * heads * head_dim, "head_layer_norm", "x");
  check_affine(gamma, beta, head_dim, "head_layer_norm");
  // Each (token, head) row of head_dim channels is one LayerNorm row.
  return layer_norm(x, tokens * heads, head_dim, gamma, beta, eps);
}

Tensor adaln_modulate(View g, View cond, View w_mod, View b_mod, size_t tokens,
                      size_t channels) {
  require_size(g.size(), tokens * channels, "adaln_modulate", "g");
  require_size(cond.size(), tokens * channels, "adaln_modulate", "cond");
  require_size(b_mod.size(), 3 * channels, "adaln_modulate", "b_mod");
  const Tensor mod = linear(silu(cond), w_mod, b_mod, tokens, channels, 3 * channels);
  const Tensor normed = layer_norm(g, tokens, channels, {}, {}, 1e-6f);
  Tensor y(g.size());
  for (size_t t = 0; t < tokens; ++t) {
    const float* shift = &mod[t * 3 * channels];
    const float* scale = shift + channels;
    const float* gate = scale + channels;
    for (size_t c = 0; c < channels; ++c) {
      const size_t i = t * channels + c;
      const double modulated = double(normed[i]) * (1.0 + double(scale[c])) + shift[c];
      y[i] = float(double(gate[c]) * modulated + g[i]);
    }
  }
  return y;
}

}  // namespace longstream::reference
