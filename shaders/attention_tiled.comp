#version 460
// Multi-head attention for GPUs, flash-attention style (online softmax, fp32, no score
// matrix in memory): a workgroup serves a block of BQ queries of one head and stages BK
// keys and values at a time in shared memory, so each is read from device memory once
// per block instead of once per query. T consecutive invocations share a query: each
// holds D/T of its head dimension, and partial scores are combined by subgroup shuffles
// (T = 1 without subgroups). Per tile: every score, the tile's maximum, one rescale of
// the running sum and output, then the weighted values.
// Push constants, masks and K/V loads come from attention_common.glsl; key tables (up to
// 4 row ranges read as one logical key sequence) and the all-masked rule (such a query
// writes zeros) as attention.comp, the portable path; keep those in step.
// K and V are f32, or f16 with KV_F16 (an f16 KV cache), or int8 with KV_I8 (an int8 cache,
// dequantised by the row's per-head scales when staged); staged and computed in fp32.
// variants: nosg=NO_SUBGROUPS f16kv=KV_F16|i8kv=KV_I8
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_control_flow_attributes : require
#ifndef NO_SUBGROUPS
#extension GL_KHR_shader_subgroup_basic : require
#extension GL_KHR_shader_subgroup_shuffle : require
#endif
#include "common.glsl"

layout(local_size_x_id = 0) in;  // BQ * T
layout(constant_id = 1) const uint D = 64;
layout(constant_id = 2) const uint MASK = 0;  // 0 none, 1 block-causal, 2 window, 3 frame table
layout(constant_id = 3) const uint BQ = 16;   // queries per workgroup
layout(constant_id = 4) const uint BK = 32;   // keys per shared tile
layout(constant_id = 5) const uint T = 8;     // invocations per query: a power of 2, D/T a multiple of 4
#include "attention_common.glsl"

const uint D4 = D / 4;
const uint S4 = D4 / T;  // vec4s of the head dimension per invocation
const uint WG = BQ * T;
const uint kNoKey = 0xffffffffu;

// The tile loops are unrolled where a query is split over invocations; with T = 1 (the
// fallback for GPUs without subgroup shuffles) unrolling them makes pipelines slow to build.
#ifdef NO_SUBGROUPS
#define TILE_LOOP [[dont_unroll]]
#else
#define TILE_LOOP [[unroll]]
#endif

shared vec4 k_tile[BK * D4];
shared vec4 v_tile[BK * D4];
shared uint tile_frame[BK];  // logical key frame of each tile row, kNoKey past the last key

float cluster_sum(float x) {
#ifndef NO_SUBGROUPS
  [[unroll]] for (uint o = 1; o < T; o <<= 1) x += subgroupShuffleXor(x, o);
#endif
  return x;
}

void main() {
  const uint lid = gl_LocalInvocationID.x, q_local = lid / T, part = lid % T;
  const uint blocks = (p.Tq + BQ - 1) / BQ, wg = flat_workgroup();
  const uint head = wg / blocks, q0 = (wg % blocks) * BQ;
  if (head >= p.heads) return;  // the whole workgroup
  const uint query = min(q0 + q_local, p.Tq - 1);

  Floats4 Q = Floats4(p.q);
  vec4 qv[S4], acc[S4];
  const uint qbase = (query * p.q_ld + head * D) / 4 + part * S4;
  [[unroll]] for (uint c = 0; c < S4; ++c) {
    qv[c] = Q.v[qbase + c] * p.scale;
    acc[c] = vec4(0.0);
  }
  const uint query_frame = query / p.q_per_frame + (MASK == 3 ? 0 : p.q_frame_offset);

  Uints table = Uints(p.key_table);
  const uint ranges = min(table.v[0], 4u);
  uint total = 0;
  for (uint r = 0; r < ranges; ++r) total += table.v[2 + 2 * r];

  const float kNegInf = -1.0 / 0.0;
  float m = kNegInf, l = 0.0;
  for (uint t0 = 0; t0 < total; t0 += BK) {
    // Stage keys [t0, t0 + BK) of the logical sequence (zeros past its end).
    for (uint e = lid; e < BK * D4; e += WG) {
      const uint j = e / D4, c = e % D4;
      uint logical = t0 + j;
      vec4 kv = vec4(0.0), vv = vec4(0.0);
      if (logical < total) {
        uint row = 0;
        for (uint r = 0; r < ranges; ++r) {
          uint len = table.v[2 + 2 * r];
          if (logical < len) {
            row = table.v[1 + 2 * r] + logical;
            break;
          }
          logical -= len;
        }
        const uint at = (row * p.kv_ld + head * D) / 4 + c;
        kv = load_kv4(p.k, at) * kv_scale(p.k_scale, row, head);
        vv = load_kv4(p.v, at) * kv_scale(p.v_scale, row, head);
      }
      k_tile[e] = kv;
      v_tile[e] = vv;
    }
    for (uint j = lid; j < BK; j += WG) tile_frame[j] = t0 + j < total ? (t0 + j) / p.k_per_frame : kNoKey;
    barrier();

    float s[BK];
    float tile_max = kNegInf;
    TILE_LOOP for (uint j = 0; j < BK; ++j) {
      float partial = 0.0;
      [[unroll]] for (uint c = 0; c < S4; ++c) partial += dot(qv[c], k_tile[j * D4 + part * S4 + c]);
      const float score = cluster_sum(partial);
      const uint frame = tile_frame[j];
      const bool visible = frame != kNoKey && (MASK == 0 || key_visible(query_frame, frame));
      s[j] = visible ? score : kNegInf;
      tile_max = max(tile_max, s[j]);
    }
    if (tile_max > kNegInf) {  // some key of this tile is visible to this query
      const float m_new = max(m, tile_max);
      const float correction = exp(m - m_new);  // 0 on the first visible tile
      l *= correction;
      [[unroll]] for (uint c = 0; c < S4; ++c) acc[c] *= correction;
      TILE_LOOP for (uint j = 0; j < BK; ++j) {
        const float w = exp(s[j] - m_new);  // 0 for masked keys
        l += w;
        [[unroll]] for (uint c = 0; c < S4; ++c) acc[c] += w * v_tile[j * D4 + part * S4 + c];
      }
      m = m_new;
    }
    barrier();
  }

  if (q0 + q_local < p.Tq) {
    const float inv = l > 0.0 ? 1.0 / l : 0.0;
    Floats4 O = Floats4(p.o);
    const uint obase = (query * p.out_ld + head * D) / 4 + part * S4;
    [[unroll]] for (uint c = 0; c < S4; ++c) O.v[obase + c] = acc[c] * inv;
  }
}
