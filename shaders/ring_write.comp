#version 460
// Appends `rows` rows of `cols` elements (row stride src_ld) to a KV ring: the first
// frame of a segment goes to the anchor region (rows [0, anchor_rows)), later frames to
// ring row anchor_rows + (tail + r) % ring_rows. Where it goes is a per-run value read
// from `slot` ([mode, tail]), so one recording serves every cache occupancy.
// variants: f16=DST_F16
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"

layout(local_size_x_id = 0) in;

layout(push_constant) uniform Params {
  uvec2 src, ring, slot;
  uint rows, cols, src_ld, ring_ld, anchor_rows, ring_rows;
} p;

void main() {
  uint i = flat_invocation();
  if (i >= p.rows * p.cols) return;
  uint r = i / p.cols, c = i % p.cols;
  Uints slot = Uints(p.slot);
  uint dst_row = slot.v[0] == 0 ? r : p.anchor_rows + (slot.v[1] + r) % p.ring_rows;
  const float x = Floats(p.src).v[r * p.src_ld + c];
#ifdef DST_F16
  Halfs(p.ring).v[dst_row * p.ring_ld + c] = float16_t(x);  // an f16 cache (--kv-dtype f16)
#else
  Floats(p.ring).v[dst_row * p.ring_ld + c] = x;
#endif
}
