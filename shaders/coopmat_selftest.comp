#version 460
// The cooperative-matrix fragments on one subgroup, every primitive at least once:
//   d = relu(scale * (c + a * b))      a [M, K] f16 row-major, b [K, N] f16, c and d [M, N] f32
// with M = CM_M * p.tiles_m, N = CM_N * p.tiles_n, K = CM_K * p.k_steps. b is read
// column-major from a [N, K] tensor when p.b_col_major (as W in x * W^T and K in Q * K^T),
// else row-major from [K, N]. a goes through shared memory (lanes copy, then cm_load_a), b
// and c are loaded from buffers, d is stored to shared memory and copied out by the lanes.
// The start-up self-test of the real fragments (runtime/cooperative_matrix.cpp) and the op
// test of the emulated ones. One workgroup of one subgroup (CM_SG invocations).
// variants: emu=COOPMAT_EMULATED|khr=COOPMAT_KHR
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
#include "coopmat_fragments.glsl"

layout(local_size_x_id = 0) in;  // CM_SG

layout(push_constant) uniform SelfTestParams {
  uvec2 a, b, c, d;
  uint tiles_m, tiles_n, k_steps;
  uint b_col_major;
  float scale;
} p;

shared float16_t a_tile[CM_M * CM_K];
shared float d_tile[CM_M * CM_N];

float relu(float v) { return max(v, 0.0); }

void main() {
  const uint lane = gl_SubgroupInvocationID;
  const uint K = CM_K * p.k_steps, N = CM_N * p.tiles_n;
  for (uint tm = 0; tm < p.tiles_m; ++tm)
    for (uint tn = 0; tn < p.tiles_n; ++tn) {
      CmAcc acc;
      cm_fill_acc(acc, 0.0);
      for (uint s = 0; s < p.k_steps; ++s) {
        for (uint e = lane; e < CM_M * CM_K; e += CM_SG)
          a_tile[e] = Halfs(p.a).v[(tm * CM_M + e / CM_K) * K + s * CM_K + e % CM_K];
        cm_subgroup_sync();
        CmA a;
        cm_load_a(a, a_tile, 0, CM_K, false);
        CmB b;
        if (p.b_col_major != 0) {
          cm_load_b(b, Halfs(p.b).v, tn * CM_N * K + s * CM_K, K, true);
        } else {
          cm_load_b(b, Halfs(p.b).v, s * CM_K * N + tn * CM_N, N, false);
        }
        cm_mul_add(acc, a, b);
        cm_subgroup_sync();  // a_tile is rewritten next step
      }
      CmAcc c;
      cm_load_acc(c, Floats(p.c).v, tm * CM_M * N + tn * CM_N, N, false);
      cm_acc_add(acc, c);
      cm_acc_scale(acc, p.scale);
      cm_acc_apply(acc, relu);
      cm_store_acc(acc, d_tile, 0, CM_N, false);
      cm_subgroup_sync();
      for (uint e = lane; e < CM_M * CM_N; e += CM_SG) Floats(p.d).v[(tm * CM_M + e / CM_N) * N + tn * CM_N + e % CM_N] = d_tile[e];
      cm_subgroup_sync();
    }
}
