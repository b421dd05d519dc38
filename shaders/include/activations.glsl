// Pointwise activations shared by fused epilogues and elementwise kernels.

// erf with |error| <= 1.5e-7 (Abramowitz & Stegun 7.1.26); GLSL has no erf.
float erf_approx(float x) {
  float ax = abs(x);
  float t = 1.0 / (1.0 + 0.3275911 * ax);
  float poly = t * (0.254829592 + t * (-0.284496736 + t * (1.421413741 + t * (-1.453152027 + t * 1.061405429))));
  float y = 1.0 - poly * exp(-ax * ax);
  return x < 0.0 ? -y : y;
}

// Exact (erf) GELU, as PyTorch's nn.GELU() default.
float gelu_erf(float x) { return 0.5 * x * (1.0 + erf_approx(x * 0.70710678118654752)); }
float silu(float x) { return x / (1.0 + exp(-x)); }
