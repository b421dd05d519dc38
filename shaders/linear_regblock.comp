#version 460
// y[m, n] = epilogue(sum_k x[m, k] * W[n, k] + b[n])   (W stored [N, K], as nn.Linear)
// Register-blocked, without shared memory: the CPU Vulkan (lavapipe) path; GPUs use
// linear_tiled.
//
// Shaped by how llvmpipe runs a shader: an invocation is one SIMD lane, a subgroup one
// 8-lane vector, and every load from memory is a loop over the lanes (one scalar load
// each, whether the lanes read one address or eight), costing far more than arithmetic.
// A subgroup shuffle with a uniform lane index is one broadcast instruction. So:
//   - a subgroup owns a BM x (SG*TN) tile; lane l owns columns n0 + t*SG + l (t < TN)
//     and streams their W rows itself;
//   - x is loaded once per subgroup and shared by shuffles: the lanes split into XR row
//     groups of LK lanes; for a chunk of KC = LK*KV k, lane l loads KV consecutive k of
//     each row of its row group;
//   - with WIDE every load is 64 bits: two f32 of x or W, four f16 of W or eight int8
//     codes of W (uint64_t loads, or uvec2 ones in the noint64 variant: wide_loads.glsl);
//   - X_MODE 2 (LayerNorm fused): a lane keeps its rows' (mean, rstd) in registers and
//     loads the affine of its KV k once per chunk for all its rows;
//   - the texel variant (TEXEL_LOADS) reads x and W through uniform texel buffers, four
//     consecutive k per fetch: llvmpipe (Mesa 22.3 at least) compiles a buffer-address,
//     storage-buffer or shared load to a run-time loop over the lanes whose every step
//     reloads the result vector from a just-written stack slot (a failed store-to-load
//     forward: ~22 cycles a lane on AMD Zen 3), a texel fetch to an unrolled gather
//     (~6 cycles a lane for 16 bytes). The host binds W at set 0 binding 0 (RGBA32F, or
//     RGBA16F for f16 W) and x at binding 1 (RGBA32F).
// Measured on lavapipe, see docs/performance.md.
// variants: f16w=WEIGHT_F16|i8w=WEIGHT_I8 nosg=NO_SUBGROUPS noint64=NO_INT64 texel=TEXEL_LOADS
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_control_flow_attributes : require
#ifndef NO_SUBGROUPS
#extension GL_KHR_shader_subgroup_basic : require
#extension GL_KHR_shader_subgroup_shuffle : require
#endif
#include "common.glsl"
#include "activations.glsl"
#include "linear_common.glsl"
#include "wide_loads.glsl"

layout(buffer_reference, std430, buffer_reference_align = 4) buffer Words32 { uint v[]; };

layout(local_size_x_id = 0) in;                  // a multiple of SG
layout(constant_id = 1) const uint BM = 24;      // rows of a subgroup's tile
layout(constant_id = 2) const uint TN = 4;       // columns per lane
layout(constant_id = 4) const bool WIDE = false; // 64-bit loads (conditions in graph/ops/gemm.cpp)
layout(constant_id = 5) const uint SG = 8;       // lanes sharing a tile: the subgroup size (1: NO_SUBGROUPS)
layout(constant_id = 6) const uint XR = 2;       // row groups of the x loads (divides SG and BM)

#ifdef TEXEL_LOADS
#ifdef WEIGHT_I8
layout(set = 0, binding = 0) uniform isamplerBuffer w_texels;
#else
layout(set = 0, binding = 0) uniform samplerBuffer w_texels;
#endif
layout(set = 0, binding = 1) uniform samplerBuffer x_texels;
const uint KV = 4;  // K, the x row stride (or Cin) and the offsets allow quads (graph/ops/gemm.cpp)
#else
const uint KV = WIDE ? 2 : 1;  // k per lane per x load
#endif
const uint LK = SG / XR;       // lanes along k in the x loads
const uint KC = LK * KV;       // k per chunk
const uint RB = BM / XR;       // rows per row group
#ifdef TEXEL_LOADS
const uint WR = 4;
#elif defined(WEIGHT_F16)
const uint WR = WIDE ? (KC >= 4 ? 4 : 2) : 1;  // k per W load
#elif defined(WEIGHT_I8)
const uint WR = WIDE ? (KC >= 8 ? 8 : KC >= 4 ? 4 : 2) : 1;
#else
const uint WR = WIDE ? 2 : 1;
#endif

#ifdef NO_SUBGROUPS
#define lane_value(v, j) (v)
#else
#define lane_value(v, j) subgroupShuffle(v, j)
#endif

// KV consecutive x values from element index `at` (a multiple of KV); zero where `pad`.
void load_x_run(uint at, bool pad, out float v[KV]) {
#ifdef TEXEL_LOADS
  vec4 q = texelFetch(x_texels, int(at >> 2));
  [[unroll]] for (uint c = 0; c < KV; ++c) v[c] = q[c % 4];
#else
  if (WIDE) {
    uvec2 u = load64(p.x, at >> 1);
    v[0] = uintBitsToFloat(u.x);
    v[KV - 1] = uintBitsToFloat(u.y);
  } else {
    v[0] = Floats(p.x).v[at];
  }
#endif
  [[unroll]] for (uint c = 0; c < KV; ++c) {
    if (pad) v[c] = 0.0;
    if (X_RELU) v[c] = max(v[c], 0.0);
  }
}

// The LayerNorm affine (X_MODE 2) at KV consecutive k from k (a multiple of KV).
void load_affine_run(uint k, out float lw[KV], out float lb[KV]) {
#ifdef TEXEL_LOADS
  [[unroll]] for (uint c = 0; c < KV; c += 2) {
    uvec2 a = load64(p.ln_w, (k + c) >> 1), b = load64(p.ln_b, (k + c) >> 1);
    lw[c] = uintBitsToFloat(a.x);
    lw[c + 1] = uintBitsToFloat(a.y);
    lb[c] = uintBitsToFloat(b.x);
    lb[c + 1] = uintBitsToFloat(b.y);
  }
#else
  if (WIDE) {
    uvec2 a = load64(p.ln_w, k >> 1), b = load64(p.ln_b, k >> 1);
    lw[0] = uintBitsToFloat(a.x);
    lw[KV - 1] = uintBitsToFloat(a.y);
    lb[0] = uintBitsToFloat(b.x);
    lb[KV - 1] = uintBitsToFloat(b.y);
  } else {
    lw[0] = Floats(p.ln_w).v[k];
    lb[0] = Floats(p.ln_b).v[k];
  }
#endif
}

// The signed byte c (0..3) of a little-endian word, as a float.
#define int8_code(word, c) float(bitfieldExtract(int(word), int(8 * (c)), 8))

// WR consecutive weights from element index i (a multiple of WR); int8 gives the codes
// (linear_common.glsl applies the row scales in store_output).
void load_w_run(uint i, out float v[WR]) {
#ifdef TEXEL_LOADS
  // RGBA16F views convert f16 W; R8G8B8A8_SINT ones give four int8 codes.
  vec4 q = vec4(texelFetch(w_texels, int(i >> 2)));
  [[unroll]] for (uint c = 0; c < WR; ++c) v[c] = q[c % 4];
#elif defined(WEIGHT_I8)
  if (WR == 8) {
    uvec2 u = load64(p.w, i >> 3);
    [[unroll]] for (uint c = 0; c < 4; ++c) {
      v[c % WR] = int8_code(u.x, c);
      v[(4 + c) % WR] = int8_code(u.y, c);
    }
  } else if (WR >= 2) {  // 2 or 4 codes of one 32-bit word
    uint u = Words32(p.w).v[i >> 2];
    [[unroll]] for (uint c = 0; c < WR; ++c) v[c % WR] = int8_code(u, (i & 3u) + c);
  } else {
    v[0] = load_w(i);
  }
#elif defined(WEIGHT_F16)
  if (WR == 4) {
    uvec2 u = load64(p.w, i >> 2);
    vec2 a = unpackHalf2x16(u.x), b = unpackHalf2x16(u.y);
    v[0] = a.x;
    v[1 % WR] = a.y;
    v[2 % WR] = b.x;
    v[WR - 1] = b.y;
  } else if (WR == 2) {
    vec2 a = unpackHalf2x16(Words32(p.w).v[i >> 1]);
    v[0] = a.x;
    v[WR - 1] = a.y;
  } else {
    v[0] = float(Halfs(p.w).v[i]);
  }
#else
  if (WIDE) {
    uvec2 u = load64(p.w, i >> 1);
    v[0] = uintBitsToFloat(u.x);
    v[WR - 1] = uintBitsToFloat(u.y);
  } else {
    v[0] = Floats(p.w).v[i];
  }
#endif
}

void main() {
#ifdef NO_SUBGROUPS
  const uint lane = 0;
  const uint tile = flat_invocation();
#else
  const uint lane = gl_SubgroupInvocationID;
  const uint tile = flat_workgroup() * gl_NumSubgroups + gl_SubgroupID;
#endif
  const uint tile_w = SG * TN;
  const uint tiles_n = (p.N + tile_w - 1) / tile_w;
  const uint m0 = (tile / tiles_n) * BM, n0 = (tile % tiles_n) * tile_w;
  if (m0 >= p.M) return;  // uniform over the subgroup

  float acc[BM][TN];
  [[unroll]] for (uint i = 0; i < BM; ++i)
    [[unroll]] for (uint t = 0; t < TN; ++t) acc[i][t] = 0.0;
  uint wrow[TN];  // rows past N are clamped (computed, never stored)
  [[unroll]] for (uint t = 0; t < TN; ++t) wrow[t] = min(n0 + t * SG + lane, p.N - 1) * p.K;

  // This lane's x rows (those of row group lane / LK): dense rows start at row_at; conv
  // rows (X_MODE 1) are output pixels whose top-left input tap is (row_y, row_x).
  const uint row_group = lane / LK, k_slot = lane % LK;
  const uint kw = p.kernel >> 16, stride = p.stride_pad & 0xffffu, pad = p.stride_pad >> 16;
  uint row_at[RB];
  int row_y[RB], row_x[RB];
  float row_mean[RB], row_rstd[RB];
  [[unroll]] for (uint i = 0; i < RB; ++i) {
    uint m = min(m0 + row_group * RB + i, p.M - 1);
    row_at[i] = m * p.ldx;
    if (X_MODE == 2) {
      row_mean[i] = Floats(p.stats).v[2 * m];
      row_rstd[i] = Floats(p.stats).v[2 * m + 1];
    }
    if (X_MODE == 1) {
      uint oy = m / p.out_w, ox = m - oy * p.out_w;
      row_y[i] = int(oy * stride) - int(pad);
      row_x[i] = int(ox * stride) - int(pad);
    }
  }

  for (uint k0 = 0; k0 < p.K; k0 += KC) {
    // This lane's share of x: KV values at k0 + k_slot*KV of each of its rows (zero past K).
    const uint kx = k0 + k_slot * KV;
    const bool kin = kx < p.K;
    const uint kl = kin ? kx : p.K - KV;
    int tap_y = 0, tap_x = 0;
    uint ci = 0;
    if (X_MODE == 1) {  // one division per chunk, not per row
      uint tap = kl / p.cin;
      ci = kl - tap * p.cin;
      tap_y = int(tap / kw);
      tap_x = int(tap) - tap_y * int(kw);
    }
    float xv[RB][KV], lw[KV], lb[KV];
    if (X_MODE == 2) load_affine_run(kl, lw, lb);
    [[unroll]] for (uint i = 0; i < RB; ++i) {
      if (X_MODE == 0) {
        load_x_run(row_at[i] + kl, !kin, xv[i]);
      } else if (X_MODE == 2) {  // as linear_common.glsl's layer_normed; zero past K
        load_x_run(row_at[i] + kl, false, xv[i]);
        [[unroll]] for (uint c = 0; c < KV; ++c) {
          float normed = (xv[i][c] - row_mean[i]) * row_rstd[i];
          xv[i][c] = kin ? normed * lw[c] + lb[c] : 0.0;
        }
      } else {
        int iy = row_y[i] + tap_y, ix = row_x[i] + tap_x;
        bool inside = iy >= 0 && ix >= 0 && iy < int(p.in_h) && ix < int(p.in_w);
        load_x_run(inside ? (uint(iy) * p.in_w + uint(ix)) * p.cin + ci : 0, !(inside && kin), xv[i]);
      }
    }
    [[unroll]] for (uint g = 0; g < KC; g += WR) {
      // Weights of this lane's columns at k0 + g .. + WR (clamped past K, where x is zero).
      const uint kwt = min(k0 + g, p.K - WR);
      float wv[TN][WR];
      [[unroll]] for (uint t = 0; t < TN; ++t) load_w_run(wrow[t] + kwt, wv[t]);
      [[unroll]] for (uint r = 0; r < WR; ++r) {
        const uint kk = g + r;  // k within the chunk: held by k slot kk / KV, component kk % KV
        [[unroll]] for (uint rg = 0; rg < XR; ++rg)
          [[unroll]] for (uint i = 0; i < RB; ++i) {
            float xs = lane_value(xv[i][kk % KV], rg * LK + kk / KV);
            [[unroll]] for (uint t = 0; t < TN; ++t) acc[rg * RB + i][t] = fma(xs, wv[t][r], acc[rg * RB + i][t]);
          }
      }
    }
  }

  [[unroll]] for (uint i = 0; i < BM; ++i)
    [[unroll]] for (uint t = 0; t < TN; ++t) {
      uint m = m0 + i, n = n0 + t * SG + lane;
      if (m < p.M && n < p.N) store_output(m, n, acc[i][t]);
    }
}
