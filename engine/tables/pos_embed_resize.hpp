#pragma once
// DINOv2 positional-table resize (spec §3.3): PyTorch's antialiased bicubic
// (a = −0.5, align_corners = False, target given as a size), evaluated in float32 the way
// PyTorch's CPU kernel does it. Computed on the host once per input resolution.
//
// Against the golden tiny table (37×37 -> 4×5, torch 1.13 CPU): 1140 of 1344 values are
// bit-identical, the rest differ by a few float32 ulps (max 1.1e-8 absolute). The residue
// sits mostly in windows clipped at the upper border; no variant of the arithmetic tried
// (fusion, order, precision of weights and sums) removed it.
#include <cstddef>
#include <span>
#include <vector>

namespace longstream::tables {

// Filter taps of one axis, in -> out: output i reads inputs first[i] … first[i]+count[i]−1
// with weights[i·max_taps + j] (float32, normalised to sum 1 in float32).
struct ResampleAxis {
  size_t in_size = 0, out_size = 0, max_taps = 0;
  std::vector<size_t> first, count;
  std::vector<float> weights;
};

ResampleAxis antialiased_bicubic_axis(size_t in_size, size_t out_size);

// Resizes grid[in_rows·in_cols, channels] (row-major positions) to
// [out_rows·out_cols, channels]: along the columns first, then along the rows.
std::vector<float> resize_grid_bicubic_aa(std::span<const float> grid, size_t in_rows,
                                          size_t in_cols, size_t channels, size_t out_rows,
                                          size_t out_cols);

// The table added to [cls, patches]: pos_embed [1 + G², channels] (row 0 the cls entry,
// G = grid_size, normally 37) -> [1 + patch_rows·patch_cols, channels]. Returned unchanged
// for patch_rows = patch_cols = G (the exact 518×518 input).
std::vector<float> interpolate_pos_embed(std::span<const float> pos_embed, size_t grid_size,
                                         size_t channels, size_t patch_rows, size_t patch_cols);

}  // namespace longstream::tables
