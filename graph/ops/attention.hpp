#pragma once
// Multi-head attention (online softmax, fp32) over keys read through a key table of row
// ranges, with frame-granular masks.
#include "graph/graph.hpp"

namespace longstream::graph::ops {

enum class AttentionMask : uint32_t { None = 0, BlockCausal = 1, Window = 2, FrameTable = 3 };

// Maximum (offset, length) ranges in a key table.
constexpr int kMaxKeyRanges = 4;

struct AttentionArgs {
  Tensor q;              // Tq rows; head h at columns [h*D, (h+1)*D) of each row
  Tensor k, v;           // key / value rows, same head layout: f32, f16 or int8 codes
  // Int8 K/V only: f32 scales, head h of key row r at k_scale[r * scale_ld + h] (v_scale
  // likewise); a row's values are its codes times its head's scale.
  Tensor k_scale, v_scale;
  int64_t scale_ld = 0;
  int64_t q_ld = 0, kv_ld = 0, out_ld = 0;  // row strides (0: heads * D)
  int64_t queries = 0, heads = 0, head_dim = 0;
  int64_t kv_rows = 0;   // rows of k / v the key table may address
  float scale = 0;       // 0: 1/sqrt(head_dim)
  // Uints [1 + 2*kMaxKeyRanges]: count, then (row offset, length) pairs. Invalid: a
  // constant table covering rows [0, kv_rows).
  Tensor key_table;
  AttentionMask mask = AttentionMask::None;
  int64_t q_per_frame = 1, k_per_frame = 1, q_frame_offset = 0, window = 0;
  Tensor visible;        // FrameTable: Uints [query frames, visible_cols], nonzero = visible
  int64_t visible_cols = 0;
  Tensor out;            // optional destination
};

Tensor attention(Graph& g, const AttentionArgs& args);

// Key table contents for a list of (offset, length) ranges.
std::vector<uint32_t> key_table(const std::vector<std::pair<uint32_t, uint32_t>>& ranges);

}  // namespace longstream::graph::ops
