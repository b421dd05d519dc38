#pragma once
// In-place per-head QK LayerNorm and 2D RoPE on the q and k parts of a fused qkv tensor.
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
};

void qk_norm_rope(Graph& g, const QkNormRopeArgs& args);

}  // namespace longstream::graph::ops
