#version 460
// ImageNet normalisation of [S, 3, H, W] planar images into an HWC stack [S*H, W, 3]:
// y = (x - mean[c]) / std[c], a true float32 division as the official code does.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"

layout(local_size_x_id = 0) in;

layout(push_constant) uniform Params {
  uvec2 x, y;
  uint frames, H, W;
  float mean0, mean1, mean2, std0, std1, std2;
} p;

void main() {
  uint i = flat_invocation();
  uint plane = p.H * p.W;
  if (i >= p.frames * plane * 3) return;
  uint c = i % 3, pixel = (i / 3) % plane, frame = i / (3 * plane);
  float mean = c == 0 ? p.mean0 : (c == 1 ? p.mean1 : p.mean2);
  float sd = c == 0 ? p.std0 : (c == 1 ? p.std1 : p.std2);
  float v = Floats(p.x).v[(frame * 3 + c) * plane + pixel];
  Floats(p.y).v[i] = (v - mean) / sd;
}
