#version 460
// Appends `rows` rows of `cols` elements (row stride src_ld) to a KV ring: the first
// frame of a segment goes to the anchor region (rows [0, anchor_rows)), later frames to
// ring row anchor_rows + (tail + r) % ring_rows. Where it goes is a per-run value read
// from `slot` ([mode, tail]), so one recording serves every cache occupancy.
// An int8 ring (DST_I8) is written a head at a time: each group of head_dim columns gets
// one scale (its largest magnitude / 127, at scales[row * cols / head_dim + group]) and
// its codes; one invocation per (row, group). Otherwise one invocation per element.
// variants: f16=DST_F16|i8=DST_I8
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
#ifdef DST_I8
#include "int8_storage.glsl"
#endif

layout(local_size_x_id = 0) in;

layout(push_constant) uniform Params {
  uvec2 src, ring, slot, scales;
  uint rows, cols, src_ld, ring_ld, anchor_rows, ring_rows, head_dim;
} p;

uint destination_row(uint r) {
  Uints slot = Uints(p.slot);
  return slot.v[0] == 0 ? r : p.anchor_rows + (slot.v[1] + r) % p.ring_rows;
}

void main() {
  uint i = flat_invocation();
#ifdef DST_I8
  const uint groups = p.cols / p.head_dim;
  if (i >= p.rows * groups) return;
  const uint r = i / groups, g = i % groups, dst_row = destination_row(r);
  const uint from = r * p.src_ld + g * p.head_dim, to = dst_row * p.ring_ld + g * p.head_dim;
  Floats src = Floats(p.src);
  float amax = 0.0;
  for (uint c = 0; c < p.head_dim; ++c) amax = max(amax, abs(src.v[from + c]));
  const float scale = int8_scale(amax), inv = int8_inverse(scale);
  for (uint c = 0; c < p.head_dim; ++c) Bytes(p.ring).v[to + c] = int8_t(int8_code(src.v[from + c], inv));
  Floats(p.scales).v[dst_row * groups + g] = scale;
#else
  if (i >= p.rows * p.cols) return;
  uint r = i / p.cols, c = i % p.cols;
  uint dst_row = destination_row(r);
  const float x = Floats(p.src).v[r * p.src_ld + c];
#ifdef DST_F16
  Halfs(p.ring).v[dst_row * p.ring_ld + c] = float16_t(x);  // an f16 cache (--kv-dtype f16)
#else
  Floats(p.ring).v[dst_row * p.ring_ld + c] = x;
#endif
#endif
}
