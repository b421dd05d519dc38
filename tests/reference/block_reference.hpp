#pragma once
// Reference compositions of the ops into the network's repeated blocks (spec §0.3, §4.3,
// §7.2), for golden cross-checks and model-level tests. Built only from ops_reference.hpp.
#include <cstddef>
#include <cstdint>
#include <span>

#include "tests/reference/ops_reference.hpp"

namespace longstream::reference {

// Pre-norm transformer block weights (names as in the checkpoint). q_norm / k_norm are
// empty for blocks without QK-norm.
struct TransformerBlockWeights {
  View norm1_weight, norm1_bias;
  View qkv_weight, qkv_bias;  // [3C, C], [3C]: output [q | k | v], each head-major
  View q_norm_weight, q_norm_bias, k_norm_weight, k_norm_bias;  // [head_dim] or empty
  View proj_weight, proj_bias;
  View ls1_gamma;
  View norm2_weight, norm2_bias;
  View fc1_weight, fc1_bias, fc2_weight, fc2_bias;
  View ls2_gamma;
};

struct TransformerBlockConfig {
  size_t channels = 0, heads = 0, head_dim = 0, mlp_hidden = 0;
  float norm_eps = 1e-5f;     // norm1 / norm2
  float qk_norm_eps = 1e-5f;  // used when q_norm/k_norm weights are given
  bool rope = false;          // 2D RoPE on q and k after QK-norm
  float rope_freq = 100.0f;
};

// Keys (post-QK-norm, post-RoPE) and values of earlier tokens, [rows, heads, head_dim].
struct KvCache {
  Tensor k, v;
  size_t rows = 0;
};

// x ← x + γ₁ ⊙ Attn(LN₁(x)); x ← x + γ₂ ⊙ MLP(LN₂(x)) for x [tokens, channels].
// pos_y/pos_x: per-token RoPE positions (ignored without rope). With a cache, the queries
// attend over [cache rows…, current tokens…] (the mask indexes that logical order) and the
// current keys/values are appended to the cache afterwards.
Tensor transformer_block(View x, size_t tokens, const TransformerBlockWeights& w,
                         const TransformerBlockConfig& cfg, std::span<const int32_t> pos_y,
                         std::span<const int32_t> pos_x, const AttentionMask& mask = {},
                         KvCache* cache = nullptr);

// DPT residual conv unit with the in-place ReLU: relu(x) + conv2(relu(conv1(relu(x)))),
// both convs 3×3 pad 1 with bias, C → C.
FeatureMap residual_conv_unit(const FeatureMap& x, View conv1_weight, View conv1_bias,
                              View conv2_weight, View conv2_bias);

struct FusionBlockWeights {
  View rcu1_conv1_weight, rcu1_conv1_bias, rcu1_conv2_weight, rcu1_conv2_bias;  // may be empty
  View rcu2_conv1_weight, rcu2_conv1_bias, rcu2_conv2_weight, rcu2_conv2_bias;
  View out_conv_weight, out_conv_bias;  // 1×1
};

// refinenet: s = path (+ RCU₁(skip) when skip is given); s = RCU₂(s);
// s = bilinear_align_corners(s, out_h, out_w); out_conv 1×1.
FeatureMap fusion_block(const FeatureMap& path, const FeatureMap* skip, const FusionBlockWeights& w,
                        size_t out_h, size_t out_w);

// [tokens, channels] <-> [channels, tokens] (patch tokens as a channels-first map).
Tensor transpose(View x, size_t rows, size_t cols);

}  // namespace longstream::reference
