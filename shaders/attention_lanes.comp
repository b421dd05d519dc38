#version 460
// Multi-head attention for CPU Vulkan (lavapipe), online softmax in fp32: a subgroup
// serves SG*QL queries of one head (lane l: queries q0 + u*SG + l, u < QL), and every key
// and value row is loaded once per subgroup, each lane loading D/SG of its dimensions as
// 64-bit pairs, then broadcast to all lanes by subgroupShuffle with a uniform lane index.
// On llvmpipe every load is a loop over the lanes while such a shuffle is one instruction,
// so this needs SG*QL times fewer K/V loads than attention.comp (one invocation per query,
// each reading every key itself), which stays the portable path.
// Push constants and masks come from attention_common.glsl; key tables (up to 4 row
// ranges read as one logical key sequence) and the all-masked rule (such a query writes
// zeros) as attention.comp; keep those in step.
// Needs D a multiple of 2*SG and 8-byte aligned K/V rows (graph/ops/attention.cpp).
// K and V are f32, or f16 with KV_F16 (an f16 KV cache: four values per 64-bit load, D a
// multiple of 4*SG; the arithmetic stays fp32), or int8 codes with KV_I8 (an int8 cache:
// eight codes per 64-bit load, D a multiple of 8*SG; a key's scores and a value's weights
// take the row's per-head scales). The 64-bit loads are uint64_t, or uvec2 in the noint64
// variant (wide_loads.glsl).
// variants: f16kv=KV_F16|i8kv=KV_I8 noint64=NO_INT64
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_control_flow_attributes : require
#extension GL_KHR_shader_subgroup_basic : require
#extension GL_KHR_shader_subgroup_shuffle : require
#include "common.glsl"
#include "wide_loads.glsl"

layout(local_size_x_id = 0) in;  // a multiple of SG
layout(constant_id = 1) const uint D = 64;
layout(constant_id = 2) const uint MASK = 0;  // 0 none, 1 block-causal, 2 window, 3 frame table
layout(constant_id = 3) const uint SG = 8;    // the subgroup size
layout(constant_id = 4) const uint QL = 2;    // queries per lane
layout(constant_id = 5) const uint KB = 8;    // keys per block (one softmax rescale per block)
#include "attention_common.glsl"

const uint DS = D / SG;  // dimensions of a K/V row each lane loads
const float kNegInf = -1.0 / 0.0;

#if defined(KV_I8)
// DS consecutive int8 codes from element index `at` (a multiple of 8), as floats.
void load_run(uvec2 base, uint at, out float v[DS]) {
  [[unroll]] for (uint c = 0; c < DS; c += 8) {
    const ivec2 u = ivec2(load64(base, (at + c) >> 3));
    [[unroll]] for (uint b = 0; b < 4; ++b) {
      v[c + b] = float(bitfieldExtract(u.x, int(8 * b), 8));
      v[c + 4 + b] = float(bitfieldExtract(u.y, int(8 * b), 8));
    }
  }
}
#elif defined(KV_F16)
// DS consecutive halves from element index `at` (a multiple of 4), as floats.
void load_run(uvec2 base, uint at, out float v[DS]) {
  [[unroll]] for (uint c = 0; c < DS; c += 4) {
    const uvec2 u = load64(base, (at + c) >> 2);
    const vec2 lo = unpackHalf2x16(u.x), hi = unpackHalf2x16(u.y);
    v[c] = lo.x;
    v[c + 1] = lo.y;
    v[c + 2] = hi.x;
    v[c + 3] = hi.y;
  }
}
#else
// DS consecutive floats from element index `at` (even).
void load_run(uvec2 base, uint at, out float v[DS]) {
  [[unroll]] for (uint c = 0; c < DS; c += 2) {
    uvec2 u = load64(base, (at + c) >> 1);
    v[c] = uintBitsToFloat(u.x);
    v[c + 1] = uintBitsToFloat(u.y);
  }
}
#endif

void main() {
  const uint lane = gl_SubgroupInvocationID;
  const uint tile = flat_workgroup() * gl_NumSubgroups + gl_SubgroupID;
  const uint blocks = (p.Tq + SG * QL - 1) / (SG * QL);
  const uint head = tile / blocks, q0 = (tile % blocks) * SG * QL;
  if (head >= p.heads) return;  // the whole subgroup

  float qv[QL][D], acc[QL][D], m[QL], l[QL];
  uint query_frame[QL];
  [[unroll]] for (uint u = 0; u < QL; ++u) {
    const uint query = min(q0 + u * SG + lane, p.Tq - 1);
    const uint at = query * p.q_ld + head * D;
    [[unroll]] for (uint d = 0; d < D; ++d) {
      qv[u][d] = Floats(p.q).v[at + d] * p.scale;
      acc[u][d] = 0.0;
    }
    m[u] = kNegInf;
    l[u] = 0.0;
    query_frame[u] = query / p.q_per_frame + (MASK == 3 ? 0 : p.q_frame_offset);
  }

  Uints table = Uints(p.key_table);
  const uint ranges = table.v[0];
  const uint dim0 = head * D + lane * DS;  // this lane's share of a K/V row
  uint logical = 0;                        // logical index of the block's first key
  for (uint r = 0; r < ranges; ++r) {
    const uint start = table.v[1 + 2 * r], len = table.v[2 + 2 * r];
    for (uint n0 = 0; n0 < len; n0 += KB, logical += KB) {
      float s[QL][KB];
      [[unroll]] for (uint j = 0; j < KB; ++j) {
        const bool present = n0 + j < len;
        float kr[DS];
        load_run(p.k, (start + min(n0 + j, len - 1)) * p.kv_ld + dim0, kr);
        float score[QL];
        [[unroll]] for (uint u = 0; u < QL; ++u) score[u] = 0.0;
        [[unroll]] for (uint d = 0; d < D; ++d) {
          const float kd = subgroupShuffle(kr[d % DS], d / DS);
          [[unroll]] for (uint u = 0; u < QL; ++u) score[u] += qv[u][d] * kd;
        }
        const float ks = kv_scale(p.k_scale, start + min(n0 + j, len - 1), head);
        [[unroll]] for (uint u = 0; u < QL; ++u) score[u] *= ks;
        const uint key_frame = MASK == 0 ? 0 : (logical + j) / p.k_per_frame;
        [[unroll]] for (uint u = 0; u < QL; ++u)
          s[u][j] = present && (MASK == 0 || key_visible(query_frame[u], key_frame)) ? score[u] : kNegInf;
      }
      // One rescale per block; written without branches so all lanes stay active for the
      // shuffles below. Masked keys weigh 0; a query with no visible key so far keeps m = -inf.
      float w[QL][KB];
      [[unroll]] for (uint u = 0; u < QL; ++u) {
        float block_max = kNegInf;
        [[unroll]] for (uint j = 0; j < KB; ++j) block_max = max(block_max, s[u][j]);
        const float m_new = max(m[u], block_max);
        const float correction = m_new == kNegInf ? 1.0 : exp(m[u] - m_new);
        l[u] *= correction;
        [[unroll]] for (uint d = 0; d < D; ++d) acc[u][d] *= correction;
        [[unroll]] for (uint j = 0; j < KB; ++j) {
          w[u][j] = s[u][j] == kNegInf ? 0.0 : exp(s[u][j] - m_new);
          l[u] += w[u][j];
        }
        m[u] = m_new;
      }
      [[unroll]] for (uint j = 0; j < KB; ++j) {
        float vr[DS];
        load_run(p.v, (start + min(n0 + j, len - 1)) * p.kv_ld + dim0, vr);
        const float vs = kv_scale(p.v_scale, start + min(n0 + j, len - 1), head);
        float wv[QL];
        [[unroll]] for (uint u = 0; u < QL; ++u) wv[u] = w[u][j] * vs;
        [[unroll]] for (uint d = 0; d < D; ++d) {
          const float vd = subgroupShuffle(vr[d % DS], d / DS);
          [[unroll]] for (uint u = 0; u < QL; ++u) acc[u][d] += wv[u] * vd;
        }
      }
    }
    logical -= (KB - len % KB) % KB;  // the last block of a range may be partial
  }

  [[unroll]] for (uint u = 0; u < QL; ++u) {
    const uint query = q0 + u * SG + lane;
    if (query < p.Tq) {
      const float inv = l[u] > 0.0 ? 1.0 / l[u] : 0.0;
      const uint at = query * p.out_ld + head * D;
      [[unroll]] for (uint d = 0; d < D; ++d) Floats(p.o).v[at + d] = acc[u][d] * inv;
    }
  }
}
