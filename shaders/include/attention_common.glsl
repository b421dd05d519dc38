// What the attention kernels share (attention.comp, attention_lanes.comp,
// attention_tiled.comp): push constants, the frame-visibility rule of each mask, and
// K/V loads as f32 or, with KV_F16, from an f16 cache. Include after common.glsl and
// after the shader's MASK specialization constant.

layout(push_constant) uniform Params {
  uvec2 q, k, v, o, key_table, visible;
  uint Tq, heads, q_ld, kv_ld, out_ld;
  uint q_per_frame, k_per_frame, q_frame_offset, window, visible_cols;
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
#ifdef KV_F16
  return vec4(Halfs4(base).v[at]);
#else
  return Floats4(base).v[at];
#endif
}
