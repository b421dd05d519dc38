#pragma once
// In-place per-head QK LayerNorm and 2D RoPE on the q and k parts of a fused qkv tensor,
// optionally fused with the K/V cache append (shaders/qk_norm_rope.comp).
#include "graph/graph.hpp"

namespace longstream::graph::ops {

struct QkNormRopeArgs {
  Tensor qkv;  // [T, 3C] (q | k | v), modified in place
  int64_t tokens = 0, heads = 0, head_dim = 0;
  bool norm = false;
  Tensor q_gamma, q_beta, k_gamma, k_beta;  // [head_dim]
  float eps = 1e-5f;
  bool rope = false;
  Tensor positions;           // Ints [period, 2] (row, col) per token of a frame
  int64_t position_period = 0;  // tokens per frame (positions repeat per frame)
  Tensor cos_table, sin_table;  // [max_pos + 1, head_dim / 4]
  // Fused cache append (kernel policy fuse-qkv): the finished k and the v of every token
  // go to `ring` ([anchor_rows + ring_rows, ring_ld], f32, f16 or int8, row = k | v) at the
  // row ops::ring_write would use for `slot`; qkv's k and v are then left unchanged. An
  // int8 ring takes one scale per (row, part, head) in ring_scales ([rows, 2 * heads]:
  // the k heads, then the v heads), as ring_write with head_dim = this head_dim.
  Tensor ring, slot, ring_scales;
  int64_t ring_ld = 0, anchor_rows = 0, ring_rows = 0;
};

void qk_norm_rope(Graph& g, const QkNormRopeArgs& args);

}  // namespace longstream::graph::ops
