#pragma once
// Plain C++ reference implementations of every LongStream kernel, for the op test
// harness and the golden cross-checks. Obviously-correct loops; no Vulkan, no OpenCV.
//
// Conventions (row-major, contiguous):
//   activations        [tokens, channels]
//   multi-head q/k/v   [tokens, heads, head_dim]
//   feature maps       [channels, height, width] (one frame; a frame batch is a leading dim)
// Inputs and outputs are float32. Every dot product, convolution sum, mean and variance
// accumulates in double and is rounded to float once at the end (noted per function).
// Sizes are checked; a mismatch throws std::invalid_argument with a one-line message.
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace longstream::reference {

using Tensor = std::vector<float>;
using View = std::span<const float>;

// ---- linear_ops.cpp -------------------------------------------------------------------

// y[M,N] = x[M,K]·W[N,K]ᵀ + b[N] (b may be empty). Double accumulation over K.
Tensor linear(View x, View weight, View bias, size_t rows, size_t in_features,
              size_t out_features);
// Elementwise a + b and a ⊙ b (same sizes).
Tensor add(View a, View b);
Tensor mul(View a, View b);
// Stacks [rows_i, cols] blocks along the token (row) axis, in order.
Tensor concat_rows(std::span<const View> parts, size_t cols);
// Rows [row_begin, row_begin + row_count) of x[*, cols].
Tensor slice_rows(View x, size_t cols, size_t row_begin, size_t row_count);
// LayerScale residual: x + γ ⊙ y for x, y [rows, channels], γ [channels].
Tensor layer_scale_residual(View x, View gamma, View y, size_t rows, size_t channels);
// Per-channel affine of a [channels, plane] map: y = x·scale[c] + shift[c].
Tensor channel_affine(View x, size_t channels, size_t plane, View scale, View shift);
// Per-channel normalisation as PyTorch writes it, (x − mean[c]) / std[c] in float32
// (a true division, bit-identical to the official image normalisation).
Tensor channel_normalize(View x, size_t channels, size_t plane, View mean, View stddev);
// Mean over the leading frame axis of x[frames, per_frame]. Double accumulation.
Tensor mean_over_frames(View x, size_t frames, size_t per_frame);

// ---- activation_ops.cpp ---------------------------------------------------------------
// Elementwise, evaluated in double and rounded once.

Tensor gelu_erf(View x);  // 0.5·x·(1 + erf(x/√2)), never the tanh form
Tensor silu(View x);      // x / (1 + e^{−x})
Tensor relu(View x);
Tensor exp_act(View x);   // e^x              (depth head)
Tensor inv_log(View x);   // sign(x)·(e^{|x|} − 1)  (point head)
Tensor expp1(View x);     // 1 + e^x          (confidences)
// MLP: fc2(GELU(fc1(x))) for x [rows, in]; w1 [hidden, in], w2 [out, hidden].
Tensor mlp(View x, size_t rows, size_t in_features, View w1, View b1, size_t hidden,
           View w2, View b2, size_t out_features);
// Pose encodings p[rows, dim] (dim ≥ 7): p[3:7] ← p[3:7] / max(‖p[3:7]‖₂, 1e-8); the rest
// is copied unchanged.
Tensor normalize_quaternions(View p, size_t rows, size_t dim);

// ---- norm_ops.cpp ---------------------------------------------------------------------

// LayerNorm over the last axis of x[rows, channels], biased variance, two-pass mean and
// variance in double: (x − mean)/sqrt(var + eps)·γ + β. gamma/beta may be empty
// (no affine); both or neither.
Tensor layer_norm(View x, size_t rows, size_t channels, View gamma, View beta, float eps);
// QK-norm: LayerNorm over each head's head_dim channels of x[tokens, heads, head_dim],
// with one [head_dim] affine shared by all heads.
Tensor head_layer_norm(View x, size_t tokens, size_t heads, size_t head_dim, View gamma,
                       View beta, float eps);
// AdaLN modulation (spec §6.3) for g, cond [tokens, channels]; w_mod [3·channels,
// channels], b_mod [3·channels]:
//   (shift, scale, gate) = split3(W_mod·SiLU(cond) + b_mod)
//   y = gate ⊙ (LN₀(g) ⊙ (1 + scale) + shift) + g,   LN₀ without affine, ε = 1e-6.
Tensor adaln_modulate(View g, View cond, View w_mod, View b_mod, size_t tokens,
                      size_t channels);

// ---- rope_ops.cpp ---------------------------------------------------------------------

// 2D RoPE (spec §4.2) on x[tokens, heads, head_dim], head_dim % 4 == 0. Channels
// [0, d/2) rotate with pos_y, [d/2, d) with pos_x. In each half of size m, frequency k < m/2
// is the float32 1/(freq^(2k/m)), the angle the float32 product pos·θ_k, and the pairs
// (k, k + m/2) rotate (rotate-half): u'_k = u_k·cos − u_{k+m/2}·sin,
// u'_{k+m/2} = u_{k+m/2}·cos + u_k·sin, with cos/sin and the rotation in double.
Tensor rope2d(View x, size_t tokens, size_t heads, size_t head_dim,
              std::span<const int32_t> pos_y, std::span<const int32_t> pos_x,
              float freq = 100.0f);
// The float32 frequency θ_k of the spec, k < half/2 (shared with tests).
float rope_inv_freq(size_t k, size_t half, float freq);

// ---- int8_ops.cpp ---------------------------------------------------------------------

// Symmetric int8 codes of x[rows, cols] per run of `group` columns (cols % group == 0), as
// the int8 K/V caches store them: scale = max|x| / 127 of the run (0 for an all-zero run),
// code = x · (1/scale) to nearest, ties to even, within ±127 (0 where the scale is 0), all
// in float as the kernels compute it. So |x − code·scale| ≤ scale/2 (the stated bound).
struct Int8Rows {
  Tensor codes;   // [rows, cols], integral values
  Tensor scales;  // [rows, cols / group]
};
Int8Rows quantize_int8(View x, size_t rows, size_t cols, size_t group);
// code · scale per element.
Tensor dequantize_int8(const Int8Rows& q, size_t rows, size_t cols, size_t group);

// ---- attention_ops.cpp ----------------------------------------------------------------

enum class MaskKind {
  none,            // every key visible
  block_causal,    // query frame i sees key frames j ≤ i
  sliding_window,  // query frame i sees key frame 0 and frames max(1, i−W+1) … i (spec §4.5)
  frame_table,     // visible[local query frame][key frame]
};

// Frame bookkeeping of a mask. Query row q lies in frame query_frame_offset + q / P
// (the offset expresses a streamed frame against a cache); logical key n (the position
// in the concatenation of the key ranges) lies in frame n / P. For frame_table the row
// index is the *local* query frame q / P (the offset is not added), the column n / P.
struct AttentionMask {
  MaskKind kind = MaskKind::none;
  size_t tokens_per_frame = 1;    // P
  size_t query_frame_offset = 0;  // block_causal, sliding_window
  size_t window = 0;              // sliding_window: W ≥ 1
  size_t table_key_frames = 0;    // frame_table: columns of `visible`
  std::vector<uint8_t> visible;   // frame_table: [query frames × table_key_frames], 1 = visible
};

// A contiguous run of rows [offset, offset + length) of a larger K/V buffer (a KV ring:
// anchor region plus wrapped recent tokens). The logical key sequence is the
// concatenation of the ranges in the order given.
struct KeyRange {
  size_t offset = 0;
  size_t length = 0;
};

// True when query row q may attend logical key n under `mask`.
bool key_visible(const AttentionMask& mask, size_t query_row, size_t logical_key);

// Multi-head attention: out[q, h] = Σ_n softmax_n(scale·⟨q[q,h], k[n,h]⟩ + M)·v[n,h].
// q [query_tokens, heads, head_dim]; k, v [kv_rows, heads, head_dim]; output like q.
// key_ranges empty = all kv_rows in order. Scores, softmax and the weighted sum in double.
// A query row whose keys are all masked outputs zeros (defined here; the GPU kernel does
// the same instead of producing NaN).
Tensor attention(View q, View k, View v, size_t query_tokens, size_t kv_rows, size_t heads,
                 size_t head_dim, double scale, const AttentionMask& mask = {},
                 std::span<const KeyRange> key_ranges = {});

// ---- conv_ops.cpp ---------------------------------------------------------------------

struct MapShape {
  size_t channels = 0, height = 0, width = 0;
  size_t numel() const { return channels * height * width; }
};

struct FeatureMap {
  Tensor data;  // [channels, height, width]
  MapShape shape;
};

// conv2d on in[Cin, H, W] with weight [Cout, Cin, kh, kw], bias [Cout] or empty, one
// stride and zero padding for both axes. Output size (H + 2·pad − kh)/stride + 1 (floor).
// Covers 1×1, 3×3 stride 1/2 pad 1 and the 14×14 stride-14 patchify. Double accumulation.
FeatureMap conv2d(View in, MapShape in_shape, View weight, size_t out_channels,
                  size_t kernel_h, size_t kernel_w, View bias, size_t stride, size_t pad);
// Transposed conv, no padding, weight [Cin, Cout, k, k]: out size (H − 1)·stride + k;
// out[o, y, x] = b[o] + Σ_{c, i·s + a = y, j·s + b = x} in[c, i, j]·W[c, o, a, b].
// With k = stride (2 and 4 in the DPT heads) the blocks do not overlap. Double accumulation.
FeatureMap conv_transpose2d(View in, MapShape in_shape, View weight, size_t out_channels,
                            size_t kernel, View bias, size_t stride);
// Bilinear resize with align_corners = True to (out_h, out_w): source coordinate
// dst·(in − 1)/(out − 1) per axis, or 0 when out == 1 (PyTorch). Double arithmetic.
FeatureMap bilinear_align_corners(View in, MapShape in_shape, size_t out_h, size_t out_w);

}  // namespace longstream::reference
