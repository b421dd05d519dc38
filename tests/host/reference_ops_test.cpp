// Hand-checked unit tests of the reference ops.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "tests/reference/block_reference.hpp"
#include "tests/reference/ops_reference.hpp"

namespace longstream::reference {
namespace {

TEST(ReferenceOps, LinearAndRowOps) {
  // x [2,3], W [2,3]
  const Tensor x = {1, 2, 3, -1, 0, 4};
  const Tensor w = {1, 0, -1, 0.5f, 0.5f, 0.5f};
  EXPECT_EQ(linear(x, w, Tensor{10, 20}, 2, 3, 2), (Tensor{8, 23, 5, 21.5f}));
  EXPECT_EQ(linear(x, w, {}, 2, 3, 2), (Tensor{-2, 3, -5, 1.5f}));
  EXPECT_THROW(linear(x, w, {}, 2, 2, 2), std::invalid_argument);
  EXPECT_EQ(add(Tensor{1, 2}, Tensor{3, 4}), (Tensor{4, 6}));
  EXPECT_EQ(mul(Tensor{1, 2}, Tensor{3, 4}), (Tensor{3, 8}));
  const Tensor a = {1, 2}, b = {3, 4, 5, 6};
  const View parts[] = {a, b};
  EXPECT_EQ(concat_rows(parts, 2), (Tensor{1, 2, 3, 4, 5, 6}));
  EXPECT_EQ(slice_rows(b, 2, 1, 1), (Tensor{5, 6}));
  EXPECT_THROW(slice_rows(b, 2, 1, 2), std::invalid_argument);
  EXPECT_EQ(layer_scale_residual(Tensor{1, 1, 2, 2}, Tensor{0.5f, 2}, Tensor{2, 3, 4, 5}, 2, 2),
            (Tensor{2, 7, 4, 12}));
  EXPECT_EQ(channel_affine(Tensor{1, 2, 3, 4}, 2, 2, Tensor{2, 3}, Tensor{1, 0}), (Tensor{3, 5, 9, 12}));
  EXPECT_EQ(channel_normalize(Tensor{1, 3}, 2, 1, Tensor{0.5f, 1}, Tensor{0.25f, 4}), (Tensor{2, 0.5f}));
  EXPECT_EQ(mean_over_frames(Tensor{1, 2, 3, 6}, 2, 2), (Tensor{2, 4}));
}

TEST(ReferenceOps, Activations) {
  const Tensor x = {-1, 0, 1};
  const Tensor g = gelu_erf(x);
  EXPECT_NEAR(g[0], -0.15865525f, 1e-7);
  EXPECT_EQ(g[1], 0.0f);
  EXPECT_NEAR(g[2], 0.84134475f, 1e-7);
  EXPECT_NEAR(silu(x)[2], 0.73105858f, 1e-7);
  EXPECT_EQ(relu(x), (Tensor{0, 0, 1}));
  EXPECT_NEAR(exp_act(x)[2], 2.7182818f, 1e-6);
  const Tensor il = inv_log(x);
  EXPECT_NEAR(il[0], -1.7182818f, 1e-6);
  EXPECT_EQ(il[1], 0.0f);
  EXPECT_NEAR(il[2], 1.7182818f, 1e-6);
  EXPECT_EQ(expp1(x)[1], 2.0f);
}

TEST(ReferenceOps, MlpIsLinearGeluLinear) {
  const Tensor x = {1, -2};                  // [1, 2]
  const Tensor w1 = {1, 0, 0, 1, 1, 1};      // [3, 2]
  const Tensor w2 = {1, 1, 1};               // [1, 3]
  const Tensor y = mlp(x, 1, 2, w1, {}, 3, w2, Tensor{0.5f}, 1);
  const double expected = 0.5 + (0.5 * 1 * (1 + std::erf(1 / std::sqrt(2.0)))) +
                          (0.5 * -2 * (1 + std::erf(-2 / std::sqrt(2.0)))) +
                          (0.5 * -1 * (1 + std::erf(-1 / std::sqrt(2.0))));
  EXPECT_NEAR(y[0], expected, 1e-6);
}

TEST(ReferenceOps, QuaternionNormalisation) {
  const Tensor p = {1, 2, 3, 0, 0, 3, 4, 7, 8, 0, 0, 0, 0, 0, 0, 0, 5, 6};
  const Tensor q = normalize_quaternions(p, 2, 9);
  EXPECT_EQ(q, (Tensor{1, 2, 3, 0, 0, 0.6f, 0.8f, 7, 8, 0, 0, 0, 0, 0, 0, 0, 5, 6}));
  // Below the 1e-8 floor the quaternion is divided by 1e-8, not renormalised.
  const Tensor tiny = normalize_quaternions(Tensor{0, 0, 0, 1e-9f, 0, 0, 0}, 1, 7);
  EXPECT_NEAR(tiny[3], 0.1f, 1e-7);
}

TEST(ReferenceOps, LayerNorm) {
  const Tensor x = {1, 2, 3, 4};
  const Tensor y = layer_norm(x, 1, 4, {}, {}, 0.0f);
  const double s = std::sqrt(1.25);
  EXPECT_NEAR(y[0], -1.5 / s, 1e-7);
  EXPECT_NEAR(y[3], 1.5 / s, 1e-7);
  const Tensor z = layer_norm(x, 2, 2, Tensor{2, 1}, Tensor{0, 10}, 1e-5f);
  const double n = 0.5 / std::sqrt(0.25 + 1e-5);
  EXPECT_NEAR(z[0], -2 * n, 1e-6);
  EXPECT_NEAR(z[1], 10 + n, 1e-6);
  EXPECT_NEAR(z[2], -2 * n, 1e-6);
  EXPECT_THROW(layer_norm(x, 1, 4, Tensor{1, 1, 1, 1}, {}, 1e-5f), std::invalid_argument);
  // Per head: [1 token, 2 heads, 2] with a shared affine.
  const Tensor h = head_layer_norm(Tensor{0, 2, 5, 9}, 1, 2, 2, Tensor{1, 1}, Tensor{0, 0}, 0.0f);
  EXPECT_EQ(h, (Tensor{-1, 1, -1, 1}));
}

TEST(ReferenceOps, AdaLnModulation) {
  const size_t c = 2;
  const Tensor g = {1, 3};
  const Tensor cond = {0.3f, -0.7f};
  const Tensor zero_w(3 * c * c, 0.0f);
  // shift = scale = gate = 0 -> identity.
  EXPECT_EQ(adaln_modulate(g, cond, zero_w, Tensor(3 * c, 0.0f), 1, c), g);
  // gate = 1, scale = 1, shift = 0.5: y = (2·LN0(g) + 0.5) + g with LN0(g) = (−1, 1)·(1/√(1+1e-6)).
  const Tensor b = {0.5f, 0.5f, 1, 1, 1, 1};
  const Tensor y = adaln_modulate(g, cond, zero_w, b, 1, c);
  const double n = 1.0 / std::sqrt(1.0 + 1e-6);
  EXPECT_NEAR(y[0], -2 * n + 0.5 + 1, 1e-6);
  EXPECT_NEAR(y[1], 2 * n + 0.5 + 3, 1e-6);
  // The shift row is the first third of W·SiLU(cond) + b.
  Tensor w(3 * c * c, 0.0f);
  w[0] = 1;  // shift[0] = silu(cond[0])
  w[2 * c * c] = 1;  // gate[0] = silu(cond[0]) (row 2c, column 0)
  const Tensor y2 = adaln_modulate(g, cond, w, Tensor(3 * c, 0.0f), 1, c);
  const double s0 = 0.3 / (1 + std::exp(-0.3));
  EXPECT_NEAR(y2[0], s0 * (-n + s0) + 1, 1e-6);
  EXPECT_NEAR(y2[1], 3, 1e-6);
}

TEST(ReferenceOps, RopeIdentityAtZeroAndHandRotation) {
  const size_t d = 8, heads = 2;
  Tensor x(2 * heads * d);
  for (size_t i = 0; i < x.size(); ++i) x[i] = float(i) - 7.5f;
  const std::vector<int32_t> zero = {0, 0};
  EXPECT_EQ(rope2d(x, 2, heads, d, zero, zero), x);
  // head_dim 8: halves of 4, frequencies θ0 = 1 and θ1 = 1/100^(2/4) = 0.1.
  const std::vector<int32_t> py = {1, 0}, px = {0, 2};
  const Tensor y = rope2d(x, 2, heads, d, py, px);
  // Token 0, head 0, y half (channels 0..3) rotated by 1 and 0.1 rad; x half unchanged.
  EXPECT_NEAR(y[0], x[0] * std::cos(1.0) - x[2] * std::sin(1.0), 1e-6);
  EXPECT_NEAR(y[2], x[2] * std::cos(1.0) + x[0] * std::sin(1.0), 1e-6);
  EXPECT_NEAR(y[1], x[1] * std::cos(0.1f) - x[3] * std::sin(0.1f), 1e-6);
  for (size_t i = 4; i < 8; ++i) EXPECT_EQ(y[i], x[i]);
  // Token 1, head 1: the x half (channels 4..7) rotated by 2·θ.
  const size_t base = (1 * heads + 1) * d;
  EXPECT_NEAR(y[base + 4], x[base + 4] * std::cos(2.0) - x[base + 6] * std::sin(2.0), 1e-5);
  EXPECT_NEAR(y[base + 7], x[base + 7] * std::cos(0.2f) + x[base + 5] * std::sin(0.2f), 1e-5);
  EXPECT_EQ(rope_inv_freq(1, 4, 100.0f), 0.1f);
}

// q, k, v of one head, head_dim 1 (values chosen so softmax weights are easy).
TEST(ReferenceOps, AttentionBasics) {
  const Tensor q = {1};
  const Tensor k = {0, 0};
  const Tensor v = {2, 4};
  EXPECT_EQ(attention(q, k, v, 1, 2, 1, 1, 1.0), Tensor{3});  // equal scores -> mean
  const Tensor k2 = {std::log(3.0f), 0};
  EXPECT_NEAR(attention(q, k2, v, 1, 2, 1, 1, 1.0)[0], (3 * 2 + 4) / 4.0, 1e-6);
  EXPECT_NEAR(attention(q, k2, v, 1, 2, 1, 1, 0.0)[0], 3.0, 1e-6);  // scale 0 -> mean
}

TEST(ReferenceOps, AttentionAllMaskedRowIsZero) {
  AttentionMask mask;
  mask.kind = MaskKind::frame_table;
  mask.tokens_per_frame = 1;
  mask.table_key_frames = 2;
  mask.visible = {1, 0, 0, 0};  // query 0 sees key 0; query 1 sees nothing
  const Tensor q = {1, 1, 1, 1};  // [2 tokens, 1 head, 2]
  const Tensor k = {1, 0, 0, 1};
  const Tensor v = {5, 6, 7, 8};
  const Tensor out = attention(q, k, v, 2, 2, 1, 2, 1.0, mask);
  EXPECT_EQ(out, (Tensor{5, 6, 0, 0}));
}

// Random-ish data of a given size.
Tensor ramp(size_t n, double f) {
  Tensor t(n);
  for (size_t i = 0; i < n; ++i) t[i] = float(std::sin(f * double(i + 1)));
  return t;
}

TEST(ReferenceOps, BlockCausalEqualsAttentionOverEarlierFrames) {
  const size_t p = 3, frames = 3, heads = 2, d = 4, row = heads * d, n = p * frames;
  const Tensor q = ramp(n * row, 0.7), k = ramp(n * row, 1.3), v = ramp(n * row, 0.4);
  AttentionMask causal;
  causal.kind = MaskKind::block_causal;
  causal.tokens_per_frame = p;
  const Tensor full = attention(q, k, v, n, n, heads, d, 0.5, causal);
  for (size_t f = 0; f < frames; ++f) {
    // Frame f against keys of frames 0..f, no mask.
    const size_t keys = (f + 1) * p;
    const Tensor qf(q.begin() + ptrdiff_t(f * p * row), q.begin() + ptrdiff_t((f + 1) * p * row));
    const Tensor kf(k.begin(), k.begin() + ptrdiff_t(keys * row));
    const Tensor vf(v.begin(), v.begin() + ptrdiff_t(keys * row));
    const Tensor expected = attention(qf, kf, vf, p, keys, heads, d, 0.5);
    // The same frame expressed as a streamed frame with a query offset.
    AttentionMask streamed = causal;
    streamed.query_frame_offset = f;
    const Tensor offset = attention(qf, k, v, p, n, heads, d, 0.5, streamed);
    for (size_t i = 0; i < expected.size(); ++i) {
      EXPECT_EQ(full[f * p * row + i], expected[i]);
      EXPECT_EQ(offset[i], expected[i]);
    }
  }
}

TEST(ReferenceOps, SlidingWindowVisibility) {
  AttentionMask m;
  m.kind = MaskKind::sliding_window;
  m.tokens_per_frame = 2;
  m.window = 3;
  // Query frame 5 (rows 10, 11) sees frames 0, 3, 4, 5.
  for (size_t key_frame = 0; key_frame < 8; ++key_frame) {
    const bool expected = key_frame == 0 || (key_frame >= 3 && key_frame <= 5);
    EXPECT_EQ(key_visible(m, 10, 2 * key_frame), expected) << key_frame;
    EXPECT_EQ(key_visible(m, 11, 2 * key_frame + 1), expected) << key_frame;
  }
  // Frames 0..W−1 see all earlier frames (equal to causal).
  for (size_t key_frame = 0; key_frame < 4; ++key_frame) EXPECT_EQ(key_visible(m, 4, 2 * key_frame), key_frame <= 2);
  // With an offset the query rows are a streamed frame 5.
  m.query_frame_offset = 5;
  EXPECT_TRUE(key_visible(m, 0, 0));
  EXPECT_FALSE(key_visible(m, 0, 2 * 2));
  EXPECT_TRUE(key_visible(m, 1, 2 * 3));
}

TEST(ReferenceOps, KeyRangesReadARingWithoutCopy) {
  const size_t heads = 2, d = 4, row = heads * d, buffer_rows = 10, tq = 3;
  const Tensor q = ramp(tq * row, 0.9), k = ramp(buffer_rows * row, 1.7), v = ramp(buffer_rows * row, 0.3);
  // Anchor rows [0, 2) plus a wrapped ring: [7, 10) then [2, 5).
  const KeyRange ranges[] = {{0, 2}, {7, 3}, {2, 3}};
  const Tensor ringed = attention(q, k, v, tq, buffer_rows, heads, d, 0.35, {}, ranges);
  Tensor kc, vc;
  for (size_t r : {0, 1, 7, 8, 9, 2, 3, 4}) {
    kc.insert(kc.end(), k.begin() + ptrdiff_t(r * row), k.begin() + ptrdiff_t((r + 1) * row));
    vc.insert(vc.end(), v.begin() + ptrdiff_t(r * row), v.begin() + ptrdiff_t((r + 1) * row));
  }
  const Tensor gathered = attention(q, kc, vc, tq, 8, heads, d, 0.35);
  EXPECT_EQ(ringed, gathered);
  // Key order does not change the result (up to rounding).
  const KeyRange reordered[] = {{2, 3}, {0, 2}, {7, 3}};
  const Tensor other = attention(q, k, v, tq, buffer_rows, heads, d, 0.35, {}, reordered);
  for (size_t i = 0; i < other.size(); ++i) EXPECT_NEAR(other[i], gathered[i], 1e-6);
  const KeyRange outside[] = {{8, 3}};
  EXPECT_THROW(attention(q, k, v, tq, buffer_rows, heads, d, 0.35, {}, outside), std::invalid_argument);
}

TEST(ReferenceOps, Conv2dShapesAndValues) {
  // 1×1 conv is a per-pixel linear map.
  const Tensor in = {1, 2, 3, 4, 10, 20, 30, 40};  // [2, 2, 2]
  const FeatureMap one = conv2d(in, {2, 2, 2}, Tensor{1, 0.5f}, 1, 1, 1, Tensor{1}, 1, 0);
  EXPECT_EQ(one.data, (Tensor{7, 13, 19, 25}));
  // 3×3 stride 2 pad 1 on 5×5 -> 3×3; all-ones kernel counts the covered inputs.
  const Tensor ones(25, 1.0f), k3(9, 1.0f);
  const FeatureMap s2 = conv2d(ones, {1, 5, 5}, k3, 1, 3, 3, {}, 2, 1);
  EXPECT_EQ(s2.shape.height, 3u);
  EXPECT_EQ(s2.shape.width, 3u);
  EXPECT_EQ(s2.data, (Tensor{4, 6, 4, 6, 9, 6, 4, 6, 4}));
  // 2×3 input, stride 2 pad 1 -> ⌈h/2⌉ × ⌈w/2⌉ = 1 × 2.
  EXPECT_EQ(conv2d(Tensor(6, 1.0f), {1, 2, 3}, k3, 1, 3, 3, {}, 2, 1).shape.width, 2u);
  // Patchify: 14×14 stride 14 sums each block for an all-ones kernel.
  Tensor img(28 * 14);
  for (size_t i = 0; i < img.size(); ++i) img[i] = (i % 28) < 14 ? 1.0f : 2.0f;
  const FeatureMap patches = conv2d(img, {1, 14, 28}, Tensor(196, 1.0f), 1, 14, 14, {}, 14, 0);
  EXPECT_EQ(patches.data, (Tensor{196, 392}));
}

TEST(ReferenceOps, ConvTransposeKernelEqualsStride) {
  // [1 channel, 1×2] -> 2 channels, k = s = 2: blocks W[c, o] scaled by the input.
  const Tensor in = {1, -2};
  const Tensor w = {1, 2, 3, 4, 0, 0, 0, 1};  // [1, 2, 2, 2]
  const FeatureMap out = conv_transpose2d(in, {1, 1, 2}, w, 2, 2, Tensor{0, 10}, 2);
  ASSERT_EQ(out.shape.height, 2u);
  ASSERT_EQ(out.shape.width, 4u);
  EXPECT_EQ(out.data, (Tensor{1, 2, -2, -4, 3, 4, -6, -8, 10, 10, 10, 10, 10, 11, 10, 8}));
}

TEST(ReferenceOps, BilinearAlignCorners) {
  const Tensor in = {0, 1, 2, 3, 4, 5};  // [1, 2, 3]
  const FeatureMap up = bilinear_align_corners(in, {1, 2, 3}, 3, 5);
  // Corners preserved.
  EXPECT_EQ(up.data[0], 0.0f);
  EXPECT_EQ(up.data[4], 2.0f);
  EXPECT_EQ(up.data[10], 3.0f);
  EXPECT_EQ(up.data[14], 5.0f);
  // Middle row is the average of the two input rows; x = 1 maps to source 0.5.
  EXPECT_FLOAT_EQ(up.data[5], 1.5f);
  EXPECT_FLOAT_EQ(up.data[6], 2.0f);
  // Same size is the identity; size 1 takes source index 0 (PyTorch).
  EXPECT_EQ(bilinear_align_corners(in, {1, 2, 3}, 2, 3).data, in);
  EXPECT_EQ(bilinear_align_corners(in, {1, 2, 3}, 1, 1).data, Tensor{0});
  // Non-integer ratio 3 -> 7: dst 1 reads source 1/3.
  const FeatureMap line = bilinear_align_corners(Tensor{0, 3, 9}, {1, 1, 3}, 1, 7);
  EXPECT_FLOAT_EQ(line.data[1], 1.0f);
  EXPECT_FLOAT_EQ(line.data[4], 5.0f);
  EXPECT_EQ(line.data[6], 9.0f);
}

TEST(ReferenceOps, TransformerBlockCacheMatchesCausalBatch) {
  // Two frames through a block with QK-norm and RoPE: batch with the block-causal mask
  // equals streaming frame by frame with a KV cache (spec §4.6).
  const size_t c = 8, heads = 2, hd = 4, hidden = 16, p = 3;
  std::vector<Tensor> store;
  auto make = [&](size_t n, double f) -> View {
    store.push_back(ramp(n, f));
    return store.back();
  };
  store.reserve(32);
  TransformerBlockWeights w;
  w.norm1_weight = make(c, 0.2); w.norm1_bias = make(c, 0.5);
  w.qkv_weight = make(3 * c * c, 0.31); w.qkv_bias = make(3 * c, 0.7);
  w.q_norm_weight = make(hd, 0.9); w.q_norm_bias = make(hd, 1.1);
  w.k_norm_weight = make(hd, 1.3); w.k_norm_bias = make(hd, 1.7);
  w.proj_weight = make(c * c, 0.27); w.proj_bias = make(c, 0.19);
  w.ls1_gamma = make(c, 0.45); w.norm2_weight = make(c, 0.8); w.norm2_bias = make(c, 0.6);
  w.fc1_weight = make(hidden * c, 0.13); w.fc1_bias = make(hidden, 0.23);
  w.fc2_weight = make(c * hidden, 0.17); w.fc2_bias = make(c, 0.29);
  w.ls2_gamma = make(c, 0.33);
  TransformerBlockConfig cfg{c, heads, hd, hidden, 1e-5f, 1e-5f, true, 100.0f};
  const std::vector<int32_t> py = {0, 1, 2}, px = {0, 1, 1};
  const std::vector<int32_t> py2 = {0, 1, 2, 0, 1, 2}, px2 = {0, 1, 1, 0, 1, 1};
  const Tensor x = ramp(2 * p * c, 0.77);
  AttentionMask causal;
  causal.kind = MaskKind::block_causal;
  causal.tokens_per_frame = p;
  const Tensor batch = transformer_block(x, 2 * p, w, cfg, py2, px2, causal);
  KvCache cache;
  const Tensor f0 = transformer_block(slice_rows(x, c, 0, p), p, w, cfg, py, px, {}, &cache);
  EXPECT_EQ(cache.rows, p);
  const Tensor f1 = transformer_block(slice_rows(x, c, p, p), p, w, cfg, py, px, {}, &cache);
  EXPECT_EQ(cache.rows, 2 * p);
  for (size_t i = 0; i < p * c; ++i) {
    EXPECT_NEAR(f0[i], batch[i], 1e-6);
    EXPECT_NEAR(f1[i], batch[p * c + i], 1e-6);
  }
}

}  // namespace
}  // namespace longstream::reference
