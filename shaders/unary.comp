#version 460
// y[i] = f(x[i]) for pointwise activations; strided 2D views (rows x cols) so a channel
// range of a row can be activated in place.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
#include "activations.glsl"

layout(local_size_x_id = 0) in;
layout(constant_id = 1) const uint OP = 0;  // 0 silu 1 relu 2 gelu 3 exp 4 inv_log 5 expp1 6 scale-by-scalar

layout(push_constant) uniform Params {
  uvec2 x, y, scalar;  // scalar: device float multiplied in by OP 6 (metric scale)
  uint rows, cols, x_ld, y_ld;
} p;

void main() {
  uint i = flat_invocation();
  if (i >= p.rows * p.cols) return;
  uint r = i / p.cols, c = i % p.cols;
  float v = Floats(p.x).v[r * p.x_ld + c];
  if (OP == 0) v = silu(v);
  else if (OP == 1) v = max(v, 0.0);
  else if (OP == 2) v = gelu_erf(v);
  else if (OP == 3) v = exp(v);
  else if (OP == 4) v = sign(v) * (exp(abs(v)) - 1.0);
  else if (OP == 5) v = 1.0 + exp(v);
  else if (OP == 6) v = v * Floats(p.scalar).v[0];
  Floats(p.y).v[r * p.y_ld + c] = v;
}
