#version 460
// In place on the q and k parts of a fused qkv buffer ([T, 3C] rows, head h at channels
// h*D of each part): optional per-head LayerNorm (affine [D] shared by all heads, one
// module for q and one for k), then optional 2D RoPE. One invocation per (token, head,
// q|k).
// RoPE (spec 4.2): channels [0, D/2) rotate with the row position, [D/2, D) with the
// column; within a half of m channels, pair (j, j + m/2) rotates by angle pos * theta_j,
// with cos/sin read from host tables [max_pos + 1, m/2].
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"

layout(local_size_x_id = 0) in;
layout(constant_id = 1) const uint D = 64;
layout(constant_id = 2) const bool NORM = true;
layout(constant_id = 3) const bool ROPE = true;

layout(push_constant) uniform Params {
  uvec2 qkv, q_gamma, q_beta, k_gamma, k_beta, positions, cos_table, sin_table;
  uint tokens, heads, ld, part_stride;  // part_stride: channels from q to k (= C)
  uint pos_period;                      // positions repeat every pos_period tokens (one frame)
  float eps;
} p;

void main() {
  uint i = flat_invocation();
  if (i >= p.tokens * p.heads * 2) return;
  uint part = i % 2, head = (i / 2) % p.heads, token = i / (2 * p.heads);
  Floats buf = Floats(p.qkv);
  uint base = token * p.ld + part * p.part_stride + head * D;
  float v[D];
  for (uint c = 0; c < D; ++c) v[c] = buf.v[base + c];
  if (NORM) {
    float mean = 0.0;
    for (uint c = 0; c < D; ++c) mean += v[c];
    mean /= float(D);
    float var = 0.0;
    for (uint c = 0; c < D; ++c) var += (v[c] - mean) * (v[c] - mean);
    float rstd = 1.0 / sqrt(var / float(D) + p.eps);
    Floats g = Floats(part == 0 ? p.q_gamma : p.k_gamma), b = Floats(part == 0 ? p.q_beta : p.k_beta);
    for (uint c = 0; c < D; ++c) v[c] = (v[c] - mean) * rstd * g.v[c] + b.v[c];
  }
  if (ROPE) {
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
  for (uint c = 0; c < D; ++c) buf.v[base + c] = v[c];
}
