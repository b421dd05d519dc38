#version 460
// y = epilogue(x * W^T + b) with shared-memory tiles: a workgroup computes a BM x BN
// block, staging BK-wide slices of x and W in shared memory; each invocation keeps a
// TM x TN register block. The GPU path (lavapipe runs it too, slowly).
// variants: f16w=WEIGHT_F16|i8w=WEIGHT_I8
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
#include "activations.glsl"
#include "linear_common.glsl"

layout(local_size_x_id = 0) in;  // must equal (BM / TM) * (BN / TN)
layout(constant_id = 1) const uint TM = 4;
layout(constant_id = 2) const uint TN = 4;
layout(constant_id = 5) const uint BM = 64;
layout(constant_id = 6) const uint BN = 64;
layout(constant_id = 7) const uint BK = 16;

shared float xs[BK][BM + 1];
shared float ws[BK][BN + 1];

void main() {
  uint tiles_n = (p.N + BN - 1) / BN;
  uint wg = flat_workgroup();
  uint bm0 = (wg / tiles_n) * BM, bn0 = (wg % tiles_n) * BN;
  uint lid = gl_LocalInvocationID.x;
  uint threads_n = BN / TN;
  uint tm0 = (lid / threads_n) * TM, tn0 = (lid % threads_n) * TN;
  uint nthreads = gl_WorkGroupSize.x;
  float acc[TM][TN];
  for (uint i = 0; i < TM; ++i)
    for (uint j = 0; j < TN; ++j) acc[i][j] = 0.0;
  for (uint k0 = 0; k0 < p.K; k0 += BK) {
    for (uint e = lid; e < BM * BK; e += nthreads) {
      uint r = e / BK, c = e % BK;
      uint m = bm0 + r, k = k0 + c;
      xs[c][r] = (m < p.M && k < p.K) ? load_x(m, k) : 0.0;
    }
    for (uint e = lid; e < BN * BK; e += nthreads) {
      uint r = e / BK, c = e % BK;
      uint n = bn0 + r, k = k0 + c;
      ws[c][r] = (n < p.N && k < p.K) ? load_w(n * p.K + k) : 0.0;
    }
    barrier();
    for (uint c = 0; c < BK; ++c) {
      float a[TM], b[TN];
      for (uint i = 0; i < TM; ++i) a[i] = xs[c][tm0 + i];
      for (uint j = 0; j < TN; ++j) b[j] = ws[c][tn0 + j];
      for (uint i = 0; i < TM; ++i)
        for (uint j = 0; j < TN; ++j) acc[i][j] += a[i] * b[j];
    }
    barrier();
  }
  for (uint i = 0; i < TM; ++i)
    for (uint j = 0; j < TN; ++j) {
      uint m = bm0 + tm0 + i, n = bn0 + tn0 + j;
      if (m < p.M && n < p.N) store_output(m, n, acc[i][j]);
    }
}
