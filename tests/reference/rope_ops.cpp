// 2D rotary position embedding in the official convention (spec §4.2).
#include <cmath>

#include "tests/reference/ops_reference.hpp"
#include "tests/reference/size_checks.hpp"

namespace longstream::reference {

using detail::require;
using detail::require_size;

float rope_inv_freq(size_t k, size_t half, float freq) {
  // float32 exponent 2k/m, float32 power (correctly rounded via double), float32 reciprocal.
  const float exponent = float(2 * k) / float(half);
  const float power = float(std::pow(double(freq), double(exponent)));
  return 1.0f / power;
}

namespace {

// Rotates one half (m channels at u) by position p.
void rotate_half_block(const float* u, float* out, size_t m, int32_t p, float freq) {
  const size_t pairs = m / 2;
  for (size_t k = 0; k < pairs; ++k) {
    const float angle = float(p) * rope_inv_freq(k, m, freq);  // float32 product
    const double c = std::cos(double(angle));
    const double s = std::sin(double(angle));
    const double a = u[k];
    const double b = u[k + pairs];
    out[k] = float(a * c - b * s);
    out[k + pairs] = float(b * c + a * s);
  }
}

}  // namespace

Tensor rope2d(View x, size_t tokens, size_t heads, size_t head_dim,
              std::span<const int32_t> pos_y, std::span<const int32_t> pos_x, float freq) {
  require(head_dim % 4 == 0 && head_dim > 0, "rope2d", "head_dim must be a positive multiple of 4");
  require_size(x.size(), tokens * heads * head_dim, "rope2d", "x");
  require_size(pos_y.size(), tokens, "rope2d", "pos_y");
  require_size(pos_x.size(), tokens, "rope2d", "pos_x");
  const size_t half = head_dim / 2;
  Tensor y(x.size());
  for (size_t t = 0; t < tokens; ++t) {
    for (size_t h = 0; h < heads; ++h) {
      const size_t base = (t * heads + h) * head_dim;
      rotate_half_block(&x[base], &y[base], half, pos_y[t], freq);
      rotate_half_block(&x[base + half], &y[base + half], half, pos_x[t], freq);
    }
  }
  return y;
}

}  // namespace longstream::reference
