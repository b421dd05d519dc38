#version 460
// Pose encoding activation per frame: translation (x metric scale, if given), unit
// quaternion p[3:7] / max(|p[3:7]|, 1e-8), field of view relu(p[7:9]).
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"

layout(local_size_x_id = 0) in;

layout(push_constant) uniform Params {
  uvec2 x, y, scale;
  uint rows, has_scale;
} p;

void main() {
  uint r = flat_invocation();
  if (r >= p.rows) return;
  Floats x = Floats(p.x), y = Floats(p.y);
  uint b = r * 9;
  float s = p.has_scale != 0 ? Floats(p.scale).v[0] : 1.0;
  for (uint i = 0; i < 3; ++i) y.v[b + i] = x.v[b + i] * s;
  vec4 q = vec4(x.v[b + 3], x.v[b + 4], x.v[b + 5], x.v[b + 6]);
  q /= max(length(q), 1e-8);
  for (uint i = 0; i < 4; ++i) y.v[b + 3 + i] = q[i];
  y.v[b + 7] = max(x.v[b + 7], 0.0);
  y.v[b + 8] = max(x.v[b + 8], 0.0);
}
