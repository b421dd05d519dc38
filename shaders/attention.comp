#version 460
// Multi-head attention with an online softmax (no score matrix is materialised):
//   out[q, h] = sum_n softmax_n(scale * <q[q,h], k[n,h]> + mask) * v[n,h]
// One invocation per (head, query); adjacent invocations share keys. Keys and values
// come from a K/V buffer through a key table of up to 4 row ranges (anchor + wrapped
// ring), read as one logical key sequence; key order does not change the result.
// A query whose keys are all masked writes zeros (not NaN).
// K and V are f32, or f16 with KV_F16 (an f16 KV cache), or int8 codes with KV_I8 (an int8
// cache: a key's scores and a value's weight take the row's per-head scales); the
// arithmetic stays fp32.
// variants: f16kv=KV_F16|i8kv=KV_I8
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"

layout(local_size_x_id = 0) in;
layout(constant_id = 1) const uint D = 64;
layout(constant_id = 2) const uint MASK = 0;  // 0 none, 1 block-causal, 2 window, 3 frame table
#include "attention_common.glsl"

void main() {
  uint i = flat_invocation();
  if (i >= p.Tq * p.heads) return;
  uint head = i / p.Tq, query = i % p.Tq;
  const uint D4 = D / 4;
  vec4 qv[D4], acc[D4];
  Floats4 Q = Floats4(p.q);
  uint qbase = (query * p.q_ld + head * D) / 4;
  for (uint c = 0; c < D4; ++c) {
    qv[c] = Q.v[qbase + c] * p.scale;
    acc[c] = vec4(0.0);
  }
  uint query_frame = query / p.q_per_frame + (MASK == 3 ? 0 : p.q_frame_offset);
  float m = -1.0 / 0.0, l = 0.0;
  Uints table = Uints(p.key_table);
  uint ranges = table.v[0], logical = 0;
  for (uint r = 0; r < ranges; ++r) {
    uint start = table.v[1 + 2 * r], len = table.v[2 + 2 * r];
    for (uint n = 0; n < len; ++n, ++logical) {
      if (MASK != 0 && !key_visible(query_frame, logical / p.k_per_frame)) continue;
      uint kbase = ((start + n) * p.kv_ld + head * D) / 4;
      float s = 0.0;
      for (uint c = 0; c < D4; ++c) s += dot(qv[c], load_kv4(p.k, kbase + c));
      s *= kv_scale(p.k_scale, start + n, head);
      if (s > m) {
        float correction = exp(m - s);  // exp(-inf) = 0 on the first key
        l *= correction;
        for (uint c = 0; c < D4; ++c) acc[c] *= correction;
        m = s;
      }
      float w = exp(s - m);
      l += w;
      const float wv = w * kv_scale(p.v_scale, start + n, head);
      for (uint c = 0; c < D4; ++c) acc[c] += wv * load_kv4(p.v, kbase + c);
    }
  }
  float inv = l > 0.0 ? 1.0 / l : 0.0;
  Floats4 O = Floats4(p.o);
  uint obase = (query * p.out_ld + head * D) / 4;
  for (uint c = 0; c < D4; ++c) O.v[obase + c] = acc[c] * inv;
}
