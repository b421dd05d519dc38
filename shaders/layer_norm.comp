#version 460
// LayerNorm over the last axis, one workgroup per row, two-pass mean / biased variance.
//   MODE 0: y = (x - mean) * rstd [* gamma + beta]
//   MODE 1: AdaLN modulation, y = gate * (LN0(x) * (1 + scale) + shift) + x, with
//           (shift | scale | gate) the row of `mod` ([rows, 3C]) and LN0 without affine.
//   MODE 2: statistics only, y[row] = (mean, rstd) ([rows, 2]), for a GEMM that normalises
//           x as it loads it (linear_common.glsl, X_MODE 2): the same values as MODE 0 uses.
// variants: subgroup=USE_SUBGROUP
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
#ifdef USE_SUBGROUP
// One subgroup per row: the workgroup is exactly one subgroup (the host requires that
// subgroup size), so the reductions need no shared memory and no barriers.
#extension GL_KHR_shader_subgroup_arithmetic : require
#endif

layout(local_size_x_id = 0) in;
layout(constant_id = 1) const uint MODE = 0;
layout(constant_id = 2) const bool AFFINE = true;

layout(push_constant) uniform Params {
  uvec2 x, y, gamma, beta, mod;
  uint rows, C, x_ld, y_ld;
  float eps;
} p;

#ifdef USE_SUBGROUP
float workgroup_sum(float v) { return subgroupAdd(v); }
#else
shared float partial[gl_WorkGroupSize.x];

float workgroup_sum(float v) {
  uint lid = gl_LocalInvocationID.x;
  partial[lid] = v;
  barrier();
  for (uint s = gl_WorkGroupSize.x / 2; s > 0; s >>= 1) {
    if (lid < s) partial[lid] += partial[lid + s];
    barrier();
  }
  float total = partial[0];
  barrier();
  return total;
}
#endif

void main() {
  uint row = flat_workgroup();
  if (row >= p.rows) return;
  uint lid = gl_LocalInvocationID.x, n = gl_WorkGroupSize.x;
  Floats x = Floats(p.x), y = Floats(p.y);
  uint base = row * p.x_ld, out_base = row * p.y_ld;
  float s = 0.0;
  for (uint c = lid; c < p.C; c += n) s += x.v[base + c];
  float mean = workgroup_sum(s) / float(p.C);
  float q = 0.0;
  for (uint c = lid; c < p.C; c += n) {
    float d = x.v[base + c] - mean;
    q += d * d;
  }
  float rstd = 1.0 / sqrt(workgroup_sum(q) / float(p.C) + p.eps);
  if (MODE == 2) {
    if (lid == 0) {
      y.v[2 * row] = mean;
      y.v[2 * row + 1] = rstd;
    }
    return;
  }
  for (uint c = lid; c < p.C; c += n) {
    float v = x.v[base + c];
    float normed = (v - mean) * rstd;
    if (MODE == 0) {
      if (AFFINE) normed = normed * Floats(p.gamma).v[c] + Floats(p.beta).v[c];
      y.v[out_base + c] = normed;
    } else {
      Floats m = Floats(p.mod);
      uint mrow = row * 3 * p.C;
      float shift = m.v[mrow + c], scale = m.v[mrow + p.C + c], gate = m.v[mrow + 2 * p.C + c];
      y.v[out_base + c] = gate * (normed * (1.0 + scale) + shift) + v;
    }
  }
}
