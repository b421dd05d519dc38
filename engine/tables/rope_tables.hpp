#pragma once
// Host tables for the aggregator's 2D RoPE (spec §4.2): per-position cos/sin and the
// per-token (y, x) positions of one frame.
#include <cstddef>
#include <cstdint>
#include <vector>

namespace longstream::tables {

// cos/sin of the float32 angle p·θ_k for p = 0 … max_pos, k < head_dim/4, as float32
// [max_pos + 1, head_dim/4] (row p, column k). θ_k = float32 1/(freq^(2k/m)), m = head_dim/2
// (one half of a head); the angle is the float32 product, cos/sin are taken in double and
// rounded. The same table serves the y half and the x half.
struct RopeTables {
  size_t positions = 0;    // max_pos + 1
  size_t frequencies = 0;  // head_dim / 4
  std::vector<float> inv_freq;  // [frequencies]
  std::vector<float> cos, sin;  // [positions, frequencies]
};

RopeTables rope_tables(size_t max_pos, size_t head_dim, float freq = 100.0f);

// float32 θ_k = 1/(freq^(2k/m)): exponent float32(2k)/float32(m), power rounded from double.
float rope_inv_freq(size_t k, size_t half, float freq);

// (y, x) per token of one frame, as [tokens, 2] int32: `special_tokens` tokens at (0, 0)
// first (6 in the aggregator: camera, 4 registers, scale), then patch (r, c) at
// (r + 1, c + 1) in row-major order.
std::vector<int32_t> rope_positions(size_t patch_rows, size_t patch_cols, size_t special_tokens);

}  // namespace longstream::tables
