// What the attention kernels share (attention.comp, attention_lanes.comp,
// attention_tiled.comp): push constants, the frame-visibility rule of each mask, and
// K/V loads as f32 or, with KV_F16, from an f16 cache, or with KV_I8 from an int8 cache
// (codes; the kernels multiply by kv_scale, the per row and head scale of the cache's
// scale tensor, [rows, scale_ld] at k_scale / v_scale). Include after common.glsl and
// after the shader's MASK specialization constant.
#ifdef KV_I8
#include "int8_storage.glsl"
#endif

layout(push_constant) uniform Params {
  uvec2 q, k, v, o, key_table, visible, k_scale, v_scale;
  uint Tq, heads, q_ld, kv_ld, out_ld;
  uint q_per_frame, k_per_frame, q_frame_offset, window, visible_cols, scale_ld;
  float scale;
} p;

// MASK: 0 none, 1 block-causal, 2 window (anchor frame 0 + the last `window` frames),
// 3 per-(query frame, key frame) table.
bool key_visible(uint query_frame, uint key_frame) {
  if (MASK == 1) return key_frame <= query_frame;
  if (MASK == 2) return key_frame <= query_frame && (key_frame == 0 || key_frame + p.window > query_frame);
  if (MASK == 3) return Uints(p.visible).v[query_frame * p.visible_cols + key_frame] != 0;
  return true;
}

// The vec4 at index `at` (in vec4 units) of a K or V row buffer.
vec4 load_kv4(uvec2 base, uint at) {
#if defined(KV_F16)
  return vec4(Halfs4(base).v[at]);
#elif defined(KV_I8)
  return vec4(ivec4(Bytes4(base).v[at]));
#else
  return Floats4(base).v[at];
#endif
}

// The factor of K/V row `row`'s head `head` (1 unless the cache is int8).
float kv_scale(uvec2 scales, uint row, uint head) {
#ifdef KV_I8
  return Floats(scales).v[row * p.scale_ld + head];
#else
  return 1.0;
#endif
}
