#version 460
// y = epilogue(x * W^T + b) on cooperative matrices (shaders/include/coopmat_fragments.glsl):
// f16 x f16 products accumulated in f32. A workgroup of SGM x SGN subgroups computes a
// BM x BN block (BM = SGM * WM * CM_M, BN = SGN * WN * CM_N); each subgroup a WM x WN grid of
// accumulator fragments. Per BK-wide slice of k, every invocation stages x (through
// load_x: dense rows, strided views, implicit im2col, ReLU prologue) and W into shared
// memory, rounding both to f16 (f32 weights too: on this path every GEMM input is f16,
// and the weights' dtype decides only their storage); then the subgroups multiply
// fragments loaded from there, W as a column-major B (B[k][n] = W[n][k]). The epilogue
// goes through shared memory: a subgroup stores one accumulator fragment, and its lanes
// apply store_output (bias, GELU, residuals, layer scale, pixel shuffle; all in f32) to
// its elements. Activations beyond the f16 range are clamped to +-65504 when staged.
// The real variant runs on tensor cores (NV); `emu` is the same kernel on the emulated
// fragments, which lavapipe runs and the op tests check.
// variants: f16w=WEIGHT_F16|i8w=WEIGHT_I8 emu=COOPMAT_EMULATED|khr=COOPMAT_KHR
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
#include "activations.glsl"
#include "linear_common.glsl"
#include "coopmat_fragments.glsl"

layout(local_size_x_id = 0) in;              // SGM * SGN * CM_SG
layout(constant_id = 1) const uint WM = 2;   // accumulator fragments per subgroup along m
layout(constant_id = 2) const uint WN = 2;   // ... along n
layout(constant_id = 5) const uint SGM = 2;  // subgroups per workgroup along m
layout(constant_id = 6) const uint SGN = 2;  // ... along n
layout(constant_id = 7) const uint BK = 32;  // k per staged slice: a multiple of CM_K

const uint BM = SGM * WM * CM_M;
const uint BN = SGN * WN * CM_N;
const uint BKP = BK + 8;  // padded row of a staged slice: rows stay 16-byte aligned, banks spread

shared float16_t xs[BM * BKP];         // x block, row-major [BM][BKP]
shared float16_t ws[BN * BKP];         // W block, row-major [BN][BKP] = B column-major
shared float outs[SGM * SGN * CM_M * CM_N];  // one accumulator fragment per subgroup

float16_t to_half(float v) { return float16_t(clamp(v, -65504.0, 65504.0)); }

void main() {
  const uint tiles_n = (p.N + BN - 1) / BN;
  const uint wg = flat_workgroup();
  const uint bm0 = (wg / tiles_n) * BM, bn0 = (wg % tiles_n) * BN;
  if (bm0 >= p.M) return;  // surplus groups of a 2D dispatch: uniform over the workgroup
  const uint lid = gl_LocalInvocationID.x, nthreads = gl_WorkGroupSize.x;
  const uint sg = gl_SubgroupID, lane = gl_SubgroupInvocationID;
  const uint sg_m = sg / SGN, sg_n = sg % SGN;

  CmAcc acc[WM * WN];
  for (uint i = 0; i < WM * WN; ++i) cm_fill_acc(acc[i], 0.0);

  for (uint k0 = 0; k0 < p.K; k0 += BK) {
    for (uint e = lid; e < BM * BK; e += nthreads) {
      const uint r = e / BK, c = e % BK, m = bm0 + r, k = k0 + c;
      xs[r * BKP + c] = to_half(m < p.M && k < p.K ? load_x(m, k) : 0.0);
    }
    for (uint e = lid; e < BN * BK; e += nthreads) {
      const uint r = e / BK, c = e % BK, n = bn0 + r, k = k0 + c;
      ws[r * BKP + c] = to_half(n < p.N && k < p.K ? load_w(n * p.K + k) : 0.0);
    }
    barrier();
    for (uint kk = 0; kk < BK; kk += CM_K) {
      CmA a[WM];
      CmB b[WN];
      for (uint i = 0; i < WM; ++i) cm_load_a(a[i], xs, ((sg_m * WM + i) * CM_M) * BKP + kk, BKP, false);
      for (uint j = 0; j < WN; ++j) cm_load_b(b[j], ws, ((sg_n * WN + j) * CM_N) * BKP + kk, BKP, true);
      for (uint i = 0; i < WM; ++i)
        for (uint j = 0; j < WN; ++j) cm_mul_add(acc[i * WN + j], a[i], b[j]);
    }
    barrier();  // the next slice overwrites xs and ws
  }

  const uint out_at = sg * CM_M * CM_N;
  for (uint i = 0; i < WM; ++i)
    for (uint j = 0; j < WN; ++j) {
      cm_store_acc(acc[i * WN + j], outs, out_at, CM_N, false);
      cm_subgroup_sync();
      const uint m0 = bm0 + (sg_m * WM + i) * CM_M, n0 = bn0 + (sg_n * WN + j) * CM_N;
      for (uint e = lane; e < CM_M * CM_N; e += CM_SG) {
        const uint m = m0 + e / CM_N, n = n0 + e % CM_N;
        if (m < p.M && n < p.N) store_output(m, n, outs[out_at + e]);
      }
      cm_subgroup_sync();  // before the next fragment overwrites this subgroup's area
    }
}
