#version 460
// c[i] = a[i] (op) b[i % nb]: elementwise add / multiply, with b broadcast along the
// leading axes when it is shorter (per-channel vectors).
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"

layout(local_size_x_id = 0) in;
layout(constant_id = 1) const uint OP = 0;  // 0 add, 1 mul

layout(push_constant) uniform Params {
  uvec2 a, b, c;
  uint n, nb;
} p;

void main() {
  uint i = flat_invocation();
  if (i >= p.n) return;
  float x = Floats(p.a).v[i], y = Floats(p.b).v[i % p.nb];
  Floats(p.c).v[i] = OP == 0 ? x + y : x * y;
}
