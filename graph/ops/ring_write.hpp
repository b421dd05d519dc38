#pragma once
#include "graph/graph.hpp"

namespace longstream::graph::ops {

struct RingWriteArgs {
  Tensor src;            // rows x cols block, row stride src_ld
  int64_t rows = 0, cols = 0, src_ld = 0;
  Tensor ring;           // [anchor_rows + ring_rows, ring_ld], f32 or f16 (values rounded to nearest)
  int64_t ring_ld = 0, anchor_rows = 0, ring_rows = 0;
  Tensor slot;           // per-run Uints [mode (0 anchor, 1 ring), tail]
};

// Appends a block to a KV ring (see shaders/ring_write.comp).
void ring_write(Graph& g, const RingWriteArgs& args);

}  // namespace longstream::graph::ops
