#version 460
// Bilinear resize of an HWC map with align_corners = True: source coordinate
// dst * (in - 1) / (out - 1) per axis (0 when out == 1), as PyTorch.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"

layout(local_size_x_id = 0) in;

layout(push_constant) uniform Params {
  uvec2 x, y;
  uint in_h, in_w, out_h, out_w, C;
} p;

void main() {
  uint i = flat_invocation();
  if (i >= p.out_h * p.out_w * p.C) return;
  uint c = i % p.C, ox = (i / p.C) % p.out_w, oy = i / (p.C * p.out_w);
  // Source coordinate dst * (in - 1) / (out - 1) split into integer and fraction with
  // integer arithmetic, so the weight carries one rounding only.
  uint ny = oy * (p.in_h - 1), dy = max(p.out_h - 1, 1u);
  uint nx = ox * (p.in_w - 1), dx = max(p.out_w - 1, 1u);
  uint y0 = p.out_h > 1 ? ny / dy : 0, x0 = p.out_w > 1 ? nx / dx : 0;
  float ly = p.out_h > 1 ? float(ny % dy) / float(dy) : 0.0;
  float lx = p.out_w > 1 ? float(nx % dx) / float(dx) : 0.0;
  uint y1 = min(y0 + 1, p.in_h - 1), x1 = min(x0 + 1, p.in_w - 1);
  Floats x = Floats(p.x);
  float a = x.v[(y0 * p.in_w + x0) * p.C + c], b = x.v[(y0 * p.in_w + x1) * p.C + c];
  float d = x.v[(y1 * p.in_w + x0) * p.C + c], e = x.v[(y1 * p.in_w + x1) * p.C + c];
  Floats(p.y).v[i] = (1.0 - ly) * ((1.0 - lx) * a + lx * b) + ly * ((1.0 - lx) * d + lx * e);
}
