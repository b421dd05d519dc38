#version 460
// The cooperative-matrix fragments on one subgroup, every primitive at least once:
//   d = relu(scale * (c + a * b))      a [M, K] f16 row-major, b [K, N] f16, c and d [M, N] f32
// with M = CM_M * p.tiles_m, N = CM_N * p.tiles_n, K = CM_K * p.k_steps. b is read
// column-major from a [N, K] tensor when p.b_col_major (as W in x * W^T and K in Q * K^T),
// else row-major from [K, N]. a goes through shared memory (lanes copy, then cm_load_a), b
// and c are loaded from buffers, d is stored to shared memory and copied out by the lanes.
// With p.attention, the attention case instead, the primitives as attention_flash.comp uses
// them: S = Q K^T (Q = a [CM_M, D], keys = b [KEYS, D] loaded column-major from shared memory,
// D = CM_K * p.k_steps), S stored to shared memory, rounded to f16 times p.scale and loaded
// back as the A of O = P V (v = c as f16 [KEYS, CM_N], row-major from shared memory); o = d
// [CM_M, CM_N].
// The start-up self-test of the real fragments (runtime/fragment_self_test.cpp) and the op
// test of the emulated ones. One workgroup of one subgroup (CM_SG invocations).
// variants: emu=COOPMAT_EMULATED|khr=COOPMAT_KHR
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
#include "coopmat_fragments.glsl"

layout(local_size_x_id = 0) in;  // CM_SG
layout(constant_id = 1) const uint KEYS = 16;  // attention case: a multiple of CM_N and CM_K

layout(push_constant) uniform SelfTestParams {
  uvec2 a, b, c, d;
  uint tiles_m, tiles_n, k_steps;
  uint b_col_major;
  float scale;
  uint attention;
} p;

shared float16_t a_tile[CM_M * CM_K];
shared float d_tile[CM_M * CM_N];
shared float16_t k_tile[CM_N * CM_K];  // attention: keys' rows, [CM_N][CM_K]
shared float16_t v_tile[CM_K * CM_N];  // attention: V rows, [CM_K][CM_N]
shared float s_sh[CM_M * KEYS];        // attention: scores
shared float16_t p_sh[CM_M * KEYS];    // attention: scaled scores as f16

float relu(float v) { return max(v, 0.0); }

void attention_case() {
  const uint lane = gl_SubgroupInvocationID;
  const uint D = CM_K * p.k_steps;
  for (uint tn = 0; tn < KEYS / CM_N; ++tn) {
    CmAcc s;
    cm_fill_acc(s, 0.0);
    for (uint st = 0; st < p.k_steps; ++st) {
      for (uint e = lane; e < CM_M * CM_K; e += CM_SG) a_tile[e] = Halfs(p.a).v[(e / CM_K) * D + st * CM_K + e % CM_K];
      for (uint e = lane; e < CM_N * CM_K; e += CM_SG)
        k_tile[e] = Halfs(p.b).v[(tn * CM_N + e / CM_K) * D + st * CM_K + e % CM_K];
      cm_subgroup_sync();
      CmA a;
      cm_load_a(a, a_tile, 0, CM_K, false);
      CmB b;
      cm_load_b(b, k_tile, 0, CM_K, true);
      cm_mul_add(s, a, b);
      cm_subgroup_sync();  // a_tile and k_tile are rewritten next step
    }
    cm_store_acc(s, s_sh, tn * CM_N, KEYS, false);
  }
  cm_subgroup_sync();
  for (uint e = lane; e < CM_M * KEYS; e += CM_SG) p_sh[e] = float16_t(p.scale * s_sh[e]);
  cm_subgroup_sync();
  CmAcc o;
  cm_fill_acc(o, 0.0);
  for (uint j = 0; j < KEYS / CM_K; ++j) {
    for (uint e = lane; e < CM_K * CM_N; e += CM_SG) v_tile[e] = Halfs(p.c).v[(j * CM_K + e / CM_N) * CM_N + e % CM_N];
    cm_subgroup_sync();
    CmA a;
    cm_load_a(a, p_sh, j * CM_K, KEYS, false);
    CmB b;
    cm_load_b(b, v_tile, 0, CM_N, false);
    cm_mul_add(o, a, b);
    cm_subgroup_sync();  // v_tile is rewritten next step
  }
  cm_store_acc(o, d_tile, 0, CM_N, false);
  cm_subgroup_sync();
  for (uint e = lane; e < CM_M * CM_N; e += CM_SG) Floats(p.d).v[e] = d_tile[e];
}

void main() {
  if (p.attention != 0) {
    attention_case();
    return;
  }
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
