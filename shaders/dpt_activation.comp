#version 460
// DPT head output activation (spec §7.3 step 5, §8): per pixel of a [pixels, D] map the
// leading D-1 channels go through the head's activation and are multiplied by the metric
// scale (float32, after the activation), the last channel is the confidence.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"

layout(local_size_x_id = 0) in;
layout(constant_id = 1) const uint ACT = 0;       // 0 linear 1 exp 2 inv_log 3 expp1
layout(constant_id = 2) const uint CONF_ACT = 3;  // same codes
layout(constant_id = 3) const uint SCALED = 0;    // 1: multiply the values by scale[0]

layout(push_constant) uniform Params {
  uvec2 x, values, conf, scale;
  uint pixels, channels;
} p;

float activate(uint op, float v) {
  if (op == 1) return exp(v);
  if (op == 2) return sign(v) * (exp(abs(v)) - 1.0);
  if (op == 3) return 1.0 + exp(v);
  return v;
}

void main() {
  uint i = flat_invocation();
  if (i >= p.pixels * p.channels) return;
  uint pixel = i / p.channels, c = i % p.channels;
  float v = Floats(p.x).v[i];
  if (c + 1 == p.channels) {
    Floats(p.conf).v[pixel] = activate(CONF_ACT, v);
    return;
  }
  float a = activate(ACT, v);
  if (SCALED == 1) a = a * Floats(p.scale).v[0];
  Floats(p.values).v[pixel * (p.channels - 1) + c] = a;
}
