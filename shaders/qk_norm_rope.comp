#version 460
// On the q and k parts of a fused qkv buffer ([T, 3C] rows, head h at channels h*D of each
// part): optional per-head LayerNorm (affine [D] shared by all heads, one module for q and
// one for k), then optional 2D RoPE. One invocation per (token, head, part).
// RoPE (spec 4.2): channels [0, D/2) rotate with the row position, [D/2, D) with the
// column; within a half of m channels, pair (j, j + m/2) rotates by angle pos * theta_j,
// with cos/sin read from host tables [max_pos + 1, m/2].
// Without RING: q and k are rewritten in place (parts q, k). With RING (the streaming
// caches; ring_write.comp's layout): q is rewritten in place, and the finished k and the
// v of each token go straight into the cache row [k | v] (parts q, k, v), so no separate
// ring_write pass re-reads them; qkv's k and v are left as the GEMM wrote them. The row
// is the anchor row `token` for the first frame of a segment (slot mode 0), else ring row
// anchor_rows + (tail + token) % ring_rows; an f16 cache (RING_F16) takes the values
// rounded to nearest, an int8 one (RING_I8) their codes at the (token, head, part)'s scale
// (largest magnitude / 127), written to ring_scales [rows, 2 * heads] at column
// (part - 1) * heads + head (ring_write.comp's int8 layout).
// variants: f16ring=RING_F16|i8ring=RING_I8
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
#ifdef RING_I8
#include "int8_storage.glsl"
#endif

layout(local_size_x_id = 0) in;
layout(constant_id = 1) const uint D = 64;
layout(constant_id = 2) const bool NORM = true;
layout(constant_id = 3) const bool ROPE = true;
layout(constant_id = 4) const bool RING = false;

layout(push_constant) uniform Params {
  uvec2 qkv, q_gamma, q_beta, k_gamma, k_beta, positions, cos_table, sin_table;
  uvec2 ring, slot;                     // RING: the cache ([rows, ring_ld]) and its per-run [mode, tail]
  uvec2 ring_scales;                    // RING_I8: the cache's scales
  uint tokens, heads, ld, part_stride;  // part_stride: channels from q to k (= C)
  uint pos_period;                      // positions repeat every pos_period tokens (one frame)
  float eps;
  uint ring_ld, anchor_rows, ring_rows;
} p;

void main() {
  const uint parts = RING ? 3 : 2;
  uint i = flat_invocation();
  if (i >= p.tokens * p.heads * parts) return;
  uint part = i % parts, head = (i / parts) % p.heads, token = i / (parts * p.heads);
  Floats buf = Floats(p.qkv);
  uint base = token * p.ld + part * p.part_stride + head * D;
  float v[D];
  for (uint c = 0; c < D; ++c) v[c] = buf.v[base + c];
  if (NORM && part < 2) {
    float mean = 0.0;
    for (uint c = 0; c < D; ++c) mean += v[c];
    mean /= float(D);
    float var = 0.0;
    for (uint c = 0; c < D; ++c) var += (v[c] - mean) * (v[c] - mean);
    float rstd = 1.0 / sqrt(var / float(D) + p.eps);
    Floats g = Floats(part == 0 ? p.q_gamma : p.k_gamma), b = Floats(part == 0 ? p.q_beta : p.k_beta);
    for (uint c = 0; c < D; ++c) v[c] = (v[c] - mean) * rstd * g.v[c] + b.v[c];
  }
  if (ROPE && part < 2) {
    const uint half_dim = D / 2, quarter = D / 4;
    Ints pos = Ints(p.positions);
    uint t = token % p.pos_period;
    for (uint axis = 0; axis < 2; ++axis) {
      int position = pos.v[t * 2 + axis];
      uint off = axis * half_dim;
      for (uint j = 0; j < quarter; ++j) {
        float c = Floats(p.cos_table).v[uint(position) * quarter + j];
        float s = Floats(p.sin_table).v[uint(position) * quarter + j];
        float a = v[off + j], b = v[off + j + quarter];
        v[off + j] = a * c - b * s;
        v[off + j + quarter] = b * c + a * s;
      }
    }
  }
  if (!RING || part == 0) {
    for (uint c = 0; c < D; ++c) buf.v[base + c] = v[c];
    return;
  }
  Uints slot = Uints(p.slot);
  uint row = slot.v[0] == 0 ? token : p.anchor_rows + (slot.v[1] + token) % p.ring_rows;
  uint at = row * p.ring_ld + (part - 1) * p.part_stride + head * D;
#if defined(RING_F16)
  for (uint c = 0; c < D; ++c) Halfs(p.ring).v[at + c] = float16_t(v[c]);
#elif defined(RING_I8)
  float amax = 0.0;
  for (uint c = 0; c < D; ++c) amax = max(amax, abs(v[c]));
  const float scale = int8_scale(amax), inv = int8_inverse(scale);
  for (uint c = 0; c < D; ++c) Bytes(p.ring).v[at + c] = int8_t(int8_code(v[c], inv));
  Floats(p.ring_scales).v[row * 2 * p.heads + (part - 1) * p.heads + head] = scale;
#else
  for (uint c = 0; c < D; ++c) Floats(p.ring).v[at + c] = v[c];
#endif
}
