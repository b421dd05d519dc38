#version 460
// y[c] = mean over r of x[r * ld + c]: the scale head's average over the frames of a call.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"

layout(local_size_x_id = 0) in;

layout(push_constant) uniform Params {
  uvec2 x, y;
  uint rows, cols, ld;
} p;

void main() {
  uint c = flat_invocation();
  if (c >= p.cols) return;
  float s = 0.0;
  for (uint r = 0; r < p.rows; ++r) s += Floats(p.x).v[r * p.ld + c];
  Floats(p.y).v[c] = s / float(p.rows);
}
