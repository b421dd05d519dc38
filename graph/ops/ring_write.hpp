#pragma once
#include "graph/graph.hpp"

namespace longstream::graph::ops {

struct RingWriteArgs {
  Tensor src;            // rows x cols block, row stride src_ld
  int64_t rows = 0, cols = 0, src_ld = 0;
  Tensor ring;           // [anchor_rows + ring_rows, ring_ld], f32, f16 (values rounded to nearest) or int8
  int64_t ring_ld = 0, anchor_rows = 0, ring_rows = 0;
  Tensor slot;           // per-run Uints [mode (0 anchor, 1 ring), tail]
  // Int8 rings only: each run of head_dim columns of a row is one head, quantised with its
  // own scale (largest magnitude / 127), stored at scales[row * cols / head_dim + run].
  Tensor scales;         // f32 [anchor_rows + ring_rows, cols / head_dim]
  int64_t head_dim = 0;
};

// Appends a block to a KV ring (see shaders/ring_write.comp).
void ring_write(Graph& g, const RingWriteArgs& args);

}  // namespace longstream::graph::ops
