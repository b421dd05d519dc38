#version 460
// Fills a float tensor with a constant (used by runtime self-tests).
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
layout(local_size_x = 64) in;
layout(buffer_reference, std430, buffer_reference_align = 4) buffer Floats { float v[]; };
layout(push_constant) uniform Params { Floats dst; uint n; float value; } p;
void main() {
  uint i = gl_GlobalInvocationID.x;
  if (i < p.n) p.dst.v[i] = p.value;
}
