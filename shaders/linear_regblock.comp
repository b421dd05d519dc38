#version 460
// y[m, n] = epilogue(sum_k x[m, k] * W[n, k] + b[n])   (W stored [N, K], as nn.Linear)
// Register-blocked: each invocation owns a TM x TN output block and streams K, with no
// shared memory. Fastest on CPU Vulkan (lavapipe); GPUs use linear_tiled.
// variant: f16w WEIGHT_F16=1
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
#include "activations.glsl"
#include "linear_common.glsl"

layout(local_size_x_id = 0) in;
layout(constant_id = 1) const uint TM = 4;
layout(constant_id = 2) const uint TN = 8;

void main() {
  uint tiles_n = (p.N + TN - 1) / TN;
  uint tile = flat_invocation();
  uint m0 = (tile / tiles_n) * TM, n0 = (tile % tiles_n) * TN;
  if (m0 >= p.M) return;
  float acc[TM][TN];
  for (uint i = 0; i < TM; ++i)
    for (uint j = 0; j < TN; ++j) acc[i][j] = 0.0;
  uint xm[TM], wrow[TN];
  for (uint i = 0; i < TM; ++i) xm[i] = min(m0 + i, p.M - 1);
  for (uint j = 0; j < TN; ++j) wrow[j] = min(n0 + j, p.N - 1) * p.K;
  if (VEC4) {
    for (uint k = 0; k < p.K; k += 4) {
      vec4 xv[TM];
      for (uint i = 0; i < TM; ++i) xv[i] = load_x4(xm[i], k);
      for (uint j = 0; j < TN; ++j) {
        vec4 wv = load_w4(wrow[j] + k);
        for (uint i = 0; i < TM; ++i) acc[i][j] += dot(xv[i], wv);
      }
    }
  } else {
    for (uint k = 0; k < p.K; ++k) {
      float xv[TM];
      for (uint i = 0; i < TM; ++i) xv[i] = load_x(xm[i], k);
      for (uint j = 0; j < TN; ++j) {
        float wv = load_w(wrow[j] + k);
        for (uint i = 0; i < TM; ++i) acc[i][j] += xv[i] * wv;
      }
    }
  }
  for (uint i = 0; i < TM; ++i)
    for (uint j = 0; j < TN; ++j)
      if (m0 + i < p.M && n0 + j < p.N) store_output(m0 + i, n0 + j, acc[i][j]);
}
