#pragma once
// UV positional embedding of the DPT heads (spec §7.4), precomputed per resolution.
#include <cstddef>
#include <vector>

namespace longstream::tables {

// torch.linspace(start, end, steps) in float32: start/end rounded to float32, step =
// (end − start)/(steps − 1) in float32, start + i·step for i < steps/2 and
// end − (steps − 1 − i)·step otherwise. steps = 1 gives {start}.
std::vector<float> linspace_f32(double start, double end, size_t steps);

// PE(channels; rows, cols) as float32 [channels, rows, cols], channels % 4 == 0, for a model
// input of aspect ratio `aspect` = W/H. Channel blocks of channels/4:
// [sin(u·ω) | cos(u·ω) | sin(v·ω) | cos(v·ω)], u the float32 column coordinate, v the row
// coordinate, ω_k = 100^(−k/(channels/4)) in double; products and sin/cos in double, then
// rounded to float32.
std::vector<float> uv_pos_embed(size_t channels, size_t rows, size_t cols, double aspect);

// What the heads add: float32(PE)·ratio in float32 (ratio 0.1 in the release).
std::vector<float> uv_pos_embed_scaled(size_t channels, size_t rows, size_t cols, double aspect,
                                       float ratio = 0.1f);

}  // namespace longstream::tables
