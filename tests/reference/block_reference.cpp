// Reference transformer block and DPT fusion block.
#include "tests/reference/block_reference.hpp"

#include <cmath>

#include "tests/reference/size_checks.hpp"

namespace longstream::reference {

using detail::require;
using detail::require_size;

Tensor transpose(View x, size_t rows, size_t cols) {
  require_size(x.size(), rows * cols, "transpose", "x");
  Tensor y(x.size());
  for (size_t r = 0; r < rows; ++r)
    for (size_t c = 0; c < cols; ++c) y[c * rows + r] = x[r * cols + c];
  return y;
}

Tensor transformer_block(View x, size_t tokens, const TransformerBlockWeights& w,
                         const TransformerBlockConfig& cfg, std::span<const int32_t> pos_y,
                         std::span<const int32_t> pos_x, const AttentionMask& mask,
                         KvCache* cache) {
  const size_t c = cfg.channels, hd = cfg.heads * cfg.head_dim;
  require(hd == c, "transformer_block", "heads x head_dim must equal channels");
  require_size(x.size(), tokens * c, "transformer_block", "x");

  // Attention branch.
  const Tensor h1 = layer_norm(x, tokens, c, w.norm1_weight, w.norm1_bias, cfg.norm_eps);
  const Tensor qkv = linear(h1, w.qkv_weight, w.qkv_bias, tokens, c, 3 * c);
  Tensor q(tokens * c), k(tokens * c), v(tokens * c);
  for (size_t t = 0; t < tokens; ++t)
    for (size_t i = 0; i < c; ++i) {
      q[t * c + i] = qkv[t * 3 * c + i];
      k[t * c + i] = qkv[t * 3 * c + c + i];
      v[t * c + i] = qkv[t * 3 * c + 2 * c + i];
    }
  if (!w.q_norm_weight.empty()) {
    q = head_layer_norm(q, tokens, cfg.heads, cfg.head_dim, w.q_norm_weight, w.q_norm_bias, cfg.qk_norm_eps);
    k = head_layer_norm(k, tokens, cfg.heads, cfg.head_dim, w.k_norm_weight, w.k_norm_bias, cfg.qk_norm_eps);
  }
  if (cfg.rope) {
    q = rope2d(q, tokens, cfg.heads, cfg.head_dim, pos_y, pos_x, cfg.rope_freq);
    k = rope2d(k, tokens, cfg.heads, cfg.head_dim, pos_y, pos_x, cfg.rope_freq);
  }
  Tensor keys = k, values = v;
  size_t key_rows = tokens;
  if (cache) {
    require(cache->k.size() == cache->rows * c && cache->v.size() == cache->rows * c,
            "transformer_block", "cache size does not match its rows");
    keys.insert(keys.begin(), cache->k.begin(), cache->k.end());
    values.insert(values.begin(), cache->v.begin(), cache->v.end());
    key_rows += cache->rows;
  }
  const Tensor attn = attention(q, keys, values, tokens, key_rows, cfg.heads, cfg.head_dim,
                                1.0 / std::sqrt(double(cfg.head_dim)), mask);
  const Tensor proj = linear(attn, w.proj_weight, w.proj_bias, tokens, c, c);
  const Tensor x1 = layer_scale_residual(x, w.ls1_gamma, proj, tokens, c);

  // MLP branch.
  const Tensor h2 = layer_norm(x1, tokens, c, w.norm2_weight, w.norm2_bias, cfg.norm_eps);
  const Tensor m = mlp(h2, tokens, c, w.fc1_weight, w.fc1_bias, cfg.mlp_hidden, w.fc2_weight,
                       w.fc2_bias, c);
  if (cache) {
    cache->k = std::move(keys);
    cache->v = std::move(values);
    cache->rows = key_rows;
  }
  return layer_scale_residual(x1, w.ls2_gamma, m, tokens, c);
}

FeatureMap residual_conv_unit(const FeatureMap& x, View conv1_weight, View conv1_bias,
                              View conv2_weight, View conv2_bias) {
  const size_t ch = x.shape.channels;
  const Tensor rx = relu(x.data);
  FeatureMap a = conv2d(rx, x.shape, conv1_weight, ch, 3, 3, conv1_bias, 1, 1);
  FeatureMap b = conv2d(relu(a.data), a.shape, conv2_weight, ch, 3, 3, conv2_bias, 1, 1);
  b.data = add(b.data, rx);  // the skip carries relu(x) (in-place ReLU upstream)
  return b;
}

FeatureMap fusion_block(const FeatureMap& path, const FeatureMap* skip, const FusionBlockWeights& w,
                        size_t out_h, size_t out_w) {
  FeatureMap s = path;
  if (skip) {
    require(skip->shape.numel() == path.shape.numel(), "fusion_block", "skip and path sizes differ");
    const FeatureMap r = residual_conv_unit(*skip, w.rcu1_conv1_weight, w.rcu1_conv1_bias,
                                            w.rcu1_conv2_weight, w.rcu1_conv2_bias);
    s.data = add(s.data, r.data);
  }
  s = residual_conv_unit(s, w.rcu2_conv1_weight, w.rcu2_conv1_bias, w.rcu2_conv2_weight, w.rcu2_conv2_bias);
  const FeatureMap up = bilinear_align_corners(s.data, s.shape, out_h, out_w);
  return conv2d(up.data, up.shape, w.out_conv_weight, s.shape.channels, 1, 1, w.out_conv_bias, 1, 0);
}

}  // namespace longstream::reference
