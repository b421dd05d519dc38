#version 460
// The start-up probe of the CPU GEMM's loads (runtime/load_timing.hpp): each lane sums
// p.n floats of its own row (rows p.n floats apart) the way linear_regblock reads W, with
// 64-bit buffer-address loads (load64), or with vec4 fetches from the uniform texel buffer
// at set 0 binding 0 in the texel variant (TEXEL_LOADS), and writes the sum to y.
// variants: noint64=NO_INT64 texel=TEXEL_LOADS
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
#include "wide_loads.glsl"

layout(local_size_x_id = 0) in;

layout(push_constant) uniform Params {
  uvec2 x, y;
  uint n;
} p;

#ifdef TEXEL_LOADS
layout(set = 0, binding = 0) uniform samplerBuffer x_texels;
#endif

void main() {
  const uint lane = flat_invocation(), row = lane * p.n;
  vec4 s = vec4(0.0);
#ifdef TEXEL_LOADS
  for (uint i = 0; i < p.n; i += 4) s += texelFetch(x_texels, int((row + i) >> 2));
#else
  for (uint i = 0; i < p.n; i += 4) {
    uvec2 a = load64(p.x, (row + i) >> 1), b = load64(p.x, (row + i + 2) >> 1);
    s += uintBitsToFloat(uvec4(a, b));
  }
#endif
  Floats(p.y).v[lane] = s.x + s.y + s.z + s.w;
}
