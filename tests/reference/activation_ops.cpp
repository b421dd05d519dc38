// Elementwise activations, the MLP and quaternion normalisation.
#include <cmath>

#include "tests/reference/ops_reference.hpp"
#include "tests/reference/size_checks.hpp"

namespace longstream::reference {

using detail::require;
using detail::require_size;

namespace {

template <typename F>
Tensor map(View x, F f) {
  Tensor y(x.size());
  for (size_t i = 0; i < x.size(); ++i) y[i] = float(f(double(x[i])));
  return y;
}

}  // namespace

Tensor gelu_erf(View x) {
  return map(x, [](double v) { return 0.5 * v * (1.0 + std::erf(v / std::sqrt(2.0))); });
}
Tensor silu(View x) {
  return map(x, [](double v) { return v / (1.0 + std::exp(-v)); });
}
Tensor relu(View x) {
  return map(x, [](double v) { return v > 0 ? v : 0.0; });
}
Tensor exp_act(View x) {
  return map(x, [](double v) { return std::exp(v); });
}
Tensor inv_log(View x) {
  return map(x, [](double v) { return std::copysign(std::expm1(std::fabs(v)), v); });
}
Tensor expp1(View x) {
  return map(x, [](double v) { return 1.0 + std::exp(v); });
}

Tensor mlp(View x, size_t rows, size_t in_features, View w1, View b1, size_t hidden,
           View w2, View b2, size_t out_features) {
  Tensor h = gelu_erf(linear(x, w1, b1, rows, in_features, hidden));
  return linear(h, w2, b2, rows, hidden, out_features);
}

Tensor normalize_quaternions(View p, size_t rows, size_t dim) {
  require(dim >= 7, "normalize_quaternions", "dim must be at least 7");
  require_size(p.size(), rows * dim, "normalize_quaternions", "p");
  Tensor y(p.begin(), p.end());
  for (size_t r = 0; r < rows; ++r) {
    double sq = 0;
    for (size_t i = 3; i < 7; ++i) sq += double(p[r * dim + i]) * p[r * dim + i];
    const double norm = std::fmax(std::sqrt(sq), 1e-8);
    for (size_t i = 3; i < 7; ++i) y[r * dim + i] = float(p[r * dim + i] / norm);
  }
  return y;
}

}  // namespace longstream::reference
