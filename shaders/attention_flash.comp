#version 460
// Fused flash attention on cooperative matrices: one workgroup per (block of NSG * CM_M
// queries, head). Subgroup g owns queries [g * CM_M, (g + 1) * CM_M) of the block; all
// subgroups share the K/V tile of BK keys staged in shared memory as f16. Per tile:
//   S = Q * K^T            on fragments (f16 inputs, f32 accumulation), stored to shared
//   online softmax         per row, in f32, by the subgroup's lanes on the shared scores:
//                          running max m and sum l, weights P = exp(scale * S - m) as f16
//   O = O * corr + P * V   P * V on fragments, added into per-lane f32 registers (each lane
//                          owns fixed elements of O, so the per-row rescale needs no
//                          knowledge of the fragments' element layout)
// Q is rounded to f16 when staged, f32 K/V too (an f16 K/V cache is used as stored, an int8
// one dequantised by its per row and head scales, then rounded); the
// scale, the softmax and O stay f32. The head dimension is zero-padded to DP (a multiple
// of the fragment sides) and the last tile's missing keys are zero rows marked invisible.
// Push constants, masks and K/V loads come from attention_common.glsl; key tables (up to
// 4 row ranges read as one logical key sequence) and the all-masked rule (such a query
// writes zeros) as attention.comp, the portable path; keep those in step.
// Only the fragment primitives (coopmat_fragments.glsl) differ between the real variant
// (GL_NV_cooperative_matrix) and the emulated one (emu), which lavapipe runs in the tests.
// variants: emu=COOPMAT_EMULATED|khr=COOPMAT_KHR f16kv=KV_F16|i8kv=KV_I8
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_control_flow_attributes : require
#include "common.glsl"
#include "coopmat_fragments.glsl"

layout(local_size_x_id = 0) in;                 // NSG * CM_SG
layout(constant_id = 1) const uint D = 64;      // head dimension
layout(constant_id = 2) const uint MASK = 0;    // 0 none, 1 block-causal, 2 window, 3 frame table
layout(constant_id = 3) const uint DP = 64;     // D padded to a multiple of CM_K and CM_N
layout(constant_id = 4) const uint BK = 32;     // keys per tile: a multiple of CM_N and CM_K
layout(constant_id = 5) const uint NSG = 4;     // subgroups per workgroup (query fragments)
#include "attention_common.glsl"

const uint BQ = NSG * CM_M;                     // queries per workgroup
const uint WG = NSG * CM_SG;
const uint FRAG = CM_M * CM_N;                  // elements of one accumulator
const uint PER_LANE = (FRAG + CM_SG - 1) / CM_SG;  // of them owned by each lane
const uint CHUNKS = DP / CM_N;                  // output fragments per row block
const uint kNoKey = 0xffffffffu;
const float kNegInf = -1.0 / 0.0;

// Loops over fragments: unrolled for the real fragments (constant indices into the lanes'
// O registers); not in the emulation, whose fragment operations are long unrolled
// sequences that would otherwise be repeated per fragment and make pipelines slow to build
// on llvmpipe (and the lanes' arrays live in memory there anyway).
#ifdef COOPMAT_EMULATED
#define FRAGMENT_LOOP [[dont_unroll]]
#else
#define FRAGMENT_LOOP [[unroll]]
#endif

shared float16_t q_sh[BQ * DP];     // the block's queries, f16, zero-padded
shared float16_t k_sh[BK * DP];     // the tile's keys (rows), f16
shared float16_t v_sh[BK * DP];     // the tile's values (rows), f16
shared float s_sh[BQ * BK];         // scores; then each subgroup's P * V chunk
shared float16_t p_sh[BQ * BK];     // softmax weights of the tile
shared float m_sh[BQ], l_sh[BQ], corr_sh[BQ];  // running max, running sum, this tile's rescale
shared uint tile_row[BK], tile_frame[BK];      // K/V buffer row and logical key frame per tile key

void main() {
  const uint lid = gl_LocalInvocationID.x, lane = gl_SubgroupInvocationID, sg = gl_SubgroupID;
  const uint blocks = (p.Tq + BQ - 1) / BQ, wg = flat_workgroup();
  const uint head = wg / blocks, q0 = (wg % blocks) * BQ;
  if (head >= p.heads) return;  // the whole workgroup

  // Stage the queries as f16 (rows past Tq and columns past D are zero).
  const uint DP4 = DP / 4;
  Floats4 Q = Floats4(p.q);
  for (uint e = lid; e < BQ * DP4; e += WG) {
    const uint row = e / DP4, c4 = e % DP4, query = q0 + row;
    vec4 x = vec4(0.0);
    if (query < p.Tq && c4 * 4 < D) x = Q.v[(query * p.q_ld + head * D) / 4 + c4];
    [[unroll]] for (uint i = 0; i < 4; ++i) q_sh[row * DP + c4 * 4 + i] = float16_t(x[i]);
  }
  for (uint r = lid; r < BQ; r += WG) {
    m_sh[r] = kNegInf;
    l_sh[r] = 0.0;
  }
  barrier();

  Uints table = Uints(p.key_table);
  const uint ranges = min(table.v[0], 4u);
  uint total = 0;
  for (uint r = 0; r < ranges; ++r) total += table.v[2 + 2 * r];

  float o[CHUNKS * PER_LANE];  // lane's elements of O: chunk c, element lane + i * CM_SG
  [[unroll]] for (uint i = 0; i < CHUNKS * PER_LANE; ++i) o[i] = 0.0;
  const uint qrow0 = sg * CM_M;  // the subgroup's first row in the block

  for (uint t0 = 0; t0 < total; t0 += BK) {
    // Buffer row and frame of each tile key (the key table is walked once per key).
    for (uint j = lid; j < BK; j += WG) {
      uint logical = t0 + j, row = 0;
      tile_frame[j] = logical < total ? logical / p.k_per_frame : kNoKey;
      if (logical < total)
        for (uint r = 0; r < ranges; ++r) {
          const uint len = table.v[2 + 2 * r];
          if (logical < len) {
            row = table.v[1 + 2 * r] + logical;
            break;
          }
          logical -= len;
        }
      tile_row[j] = row;
    }
    barrier();
    // Stage K and V as f16 (zeros past the last key and past D).
    for (uint e = lid; e < BK * DP4; e += WG) {
      const uint j = e / DP4, c4 = e % DP4;
      f16vec4 kv = f16vec4(0.0), vv = f16vec4(0.0);
      if (tile_frame[j] != kNoKey && c4 * 4 < D) {
        const uint at = (tile_row[j] * p.kv_ld + head * D) / 4 + c4;
        kv = f16vec4(load_kv4(p.k, at) * kv_scale(p.k_scale, tile_row[j], head));  // exact for an f16 cache
        vv = f16vec4(load_kv4(p.v, at) * kv_scale(p.v_scale, tile_row[j], head));
      }
      [[unroll]] for (uint i = 0; i < 4; ++i) {
        k_sh[j * DP + c4 * 4 + i] = kv[i];
        v_sh[j * DP + c4 * 4 + i] = vv[i];
      }
    }
    barrier();

    // S = Q * K^T for the subgroup's rows: K rows are B's columns (column-major load).
    FRAGMENT_LOOP for (uint n0 = 0; n0 < BK; n0 += CM_N) {
      CmAcc s;
      cm_fill_acc(s, 0.0);
      for (uint k0 = 0; k0 < DP; k0 += CM_K) {
        CmA a;
        cm_load_a(a, q_sh, qrow0 * DP + k0, DP, false);
        CmB b;
        cm_load_b(b, k_sh, n0 * DP + k0, DP, true);
        cm_mul_add(s, a, b);
      }
      cm_store_acc(s, s_sh, qrow0 * BK + n0, BK, false);
    }
    cm_subgroup_sync();

    // Online softmax, one row per lane at a time: masked and missing keys weigh 0; a
    // row with no visible key in the tile keeps its state (corr 1, P 0).
    for (uint r = lane; r < CM_M; r += CM_SG) {
      const uint row = qrow0 + r, query = min(q0 + row, p.Tq - 1);
      const uint query_frame = query / p.q_per_frame + (MASK == 3 ? 0 : p.q_frame_offset);
      float tile_max = kNegInf;
      for (uint j = 0; j < BK; ++j) {
        const uint frame = tile_frame[j];
        const bool visible = frame != kNoKey && (MASK == 0 || key_visible(query_frame, frame));
        const float score = visible ? s_sh[row * BK + j] * p.scale : kNegInf;
        s_sh[row * BK + j] = score;
        tile_max = max(tile_max, score);
      }
      float m = m_sh[row], l = l_sh[row], corr = 1.0;
      if (tile_max > kNegInf) {
        const float m_new = max(m, tile_max);
        corr = exp(m - m_new);  // 0 on the first visible tile
        l *= corr;
        for (uint j = 0; j < BK; ++j) {
          // The sum takes the rounded weight, so the f16 weights are normalised exactly.
          const float16_t w = float16_t(exp(s_sh[row * BK + j] - m_new));
          p_sh[row * BK + j] = w;
          l += float(w);
        }
        m = m_new;
      } else {
        for (uint j = 0; j < BK; ++j) p_sh[row * BK + j] = float16_t(0.0);
      }
      m_sh[row] = m;
      l_sh[row] = l;
      corr_sh[row] = corr;
    }
    cm_subgroup_sync();

    // O = O * corr + P * V, one CM_M x CM_N chunk of the head dimension at a time; the
    // chunk goes through the subgroup's score rows (no longer needed) to the lanes.
    FRAGMENT_LOOP for (uint c = 0; c < CHUNKS; ++c) {
      CmAcc pv;
      cm_fill_acc(pv, 0.0);
      for (uint k0 = 0; k0 < BK; k0 += CM_K) {
        CmA a;
        cm_load_a(a, p_sh, qrow0 * BK + k0, BK, false);
        CmB b;
        cm_load_b(b, v_sh, k0 * DP + c * CM_N, DP, false);
        cm_mul_add(pv, a, b);
      }
      cm_store_acc(pv, s_sh, qrow0 * BK, CM_N, false);
      cm_subgroup_sync();
      [[unroll]] for (uint i = 0; i < PER_LANE; ++i) {
        const uint e = lane + i * CM_SG;
        if (e < FRAG) o[c * PER_LANE + i] = o[c * PER_LANE + i] * corr_sh[qrow0 + e / CM_N] + s_sh[qrow0 * BK + e];
      }
      cm_subgroup_sync();
    }
    barrier();  // k_sh, v_sh, tile_row and tile_frame are rewritten next tile
  }

  Floats O = Floats(p.o);
  FRAGMENT_LOOP for (uint c = 0; c < CHUNKS; ++c)
    [[unroll]] for (uint i = 0; i < PER_LANE; ++i) {
      const uint e = lane + i * CM_SG, row = qrow0 + e / CM_N, col = c * CM_N + e % CM_N;
      if (e < FRAG && q0 + row < p.Tq && col < D) {
        const float l = l_sh[row];
        O.v[(q0 + row) * p.out_ld + head * D + col] = l > 0.0 ? o[c * PER_LANE + i] / l : 0.0;
      }
    }
}
