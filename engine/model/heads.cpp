#include "engine/model/heads.hpp"

#include "graph/ops/copy.hpp"
#include "graph/ops/linear.hpp"
#include "graph/ops/norm.hpp"
#include "graph/ops/pointwise.hpp"
#include "graph/ops/pose_activation.hpp"

namespace longstream::model {

namespace ops = graph::ops;
using graph::Shape;
using graph::Tensor;

Tensor build_scale_head(GraphBuilder& b, const Tensor& z, int64_t frames, int64_t P, int64_t token) {
  auto& g = b.graph();
  const int64_t D = z.shape.last();
  Tensor f = ops::mean_rows(g, z.rows(token, 1), frames, D, P * D).reshape(Shape{1, D});
  b.trace("scale_token_features_mean", f);
  const auto& widths = b.config().scale_head;
  for (size_t i = 0; i + 1 < widths.size(); ++i) {
    const std::string name = "scale_head." + std::to_string(2 * i);
    const bool last = i + 2 == widths.size();
    f = ops::linear(g, f, b.w(name + ".weight"), b.w(name + ".bias"),
                    {.epilogue = last ? ops::Epilogue::None : ops::Epilogue::Relu});
  }
  return ops::unary(g, ops::Unary::Exp, f);
}

Tensor build_pose_head(GraphBuilder& b, const Tensor& z, int64_t P, const Tensor& scale, const PoseHeadPlan& plan) {
  auto& g = b.graph();
  const auto& cfg = b.config();
  const int64_t S = plan.frames, D = z.shape.last();
  const std::string h = "rel_pose_head.";
  Tensor tokens = ops::layer_norm(g, z, D, b.w(h + "token_norm.weight"), b.w(h + "token_norm.bias"),
                                  float(cfg.rel_pose_token_norm_eps), {.x_ld = P * D, .rows = S});
  b.trace("rel_pose_token_norm", tokens);
  // Iteration 1 conditions on the learned empty encoding, the same for every frame.
  Tensor empty = b.w(h + "empty_pose_tokens");
  Tensor cond = g.transient(Shape{S, 9});
  ops::copy_block(g, empty, 0, cond, 9, S, 9);
  BlockDims d{D, cfg.rel_pose_heads, cfg.rel_pose_head_dim, int64_t(D * cfg.rel_pose_mlp_ratio),
              float(cfg.rel_pose_block_norm_eps)};
  Tensor raw;
  for (int it = 0; it < cfg.rel_pose_iterations; ++it) {
    Tensor m = ops::linear(g, it == 0 ? cond : raw, b.w(h + "embed_pose.weight"), b.w(h + "embed_pose.bias"));
    Tensor mod = ops::linear(g, ops::unary(g, ops::Unary::Silu, m), b.w(h + "poseLN_modulation.1.weight"),
                             b.w(h + "poseLN_modulation.1.bias"));
    Tensor y = ops::adaln_modulate(g, tokens, mod, float(cfg.rel_pose_adaln_norm_eps));
    for (int blk = 0; blk < cfg.rel_pose_trunk_depth; ++blk) {
      AttentionPlan ap{.tokens_per_frame = 1, .mask = ops::AttentionMask::FrameTable, .visible = plan.visible,
                       .visible_cols = plan.visible_cols ? plan.visible_cols : S};
      if (plan.kv_source) ap.kv_source = [&, it, blk](const Tensor& qkv) { return plan.kv_source(it, blk, qkv); };
      y = transformer_block(b, h + "trunk." + std::to_string(blk), d, y, nullptr, ap);
    }
    Tensor t = ops::layer_norm(g, y, D, b.w(h + "trunk_norm.weight"), b.w(h + "trunk_norm.bias"),
                               float(cfg.rel_pose_trunk_norm_eps));
    Tensor hidden = ops::linear(g, t, b.w(h + "pose_branch.fc1.weight"), b.w(h + "pose_branch.fc1.bias"),
                                {.epilogue = ops::Epilogue::Gelu});
    if (it == 0) {
      raw = ops::linear(g, hidden, b.w(h + "pose_branch.fc2.weight"), b.w(h + "pose_branch.fc2.bias"));
    } else {
      raw = ops::linear(g, hidden, b.w(h + "pose_branch.fc2.weight"), b.w(h + "pose_branch.fc2.bias"),
                        {.epilogue = ops::Epilogue::Residual, .residual = raw});
    }
    b.trace("rel_pose_iter" + std::to_string(it), ops::pose_activation(g, raw));
  }
  return ops::pose_activation(g, raw, scale);
}

std::vector<uint32_t> pose_visibility(const std::vector<int>& kf, const std::vector<int>& ref) {
  const size_t S = kf.size();
  std::vector<uint32_t> vis(S * S, 0);
  for (size_t i = 0; i < S; ++i) {
    int prev = -1;
    for (size_t j = 0; j < i; ++j)
      if (kf[j]) prev = int(j);
    for (size_t j = 0; j <= i; ++j) {
      bool v = kf[i] ? (prev < 0 || int(j) >= prev) : (int(j) == ref[i] || ref[j] == ref[i]);
      vis[i * S + j] = v ? 1 : 0;
    }
  }
  return vis;
}

}  // namespace longstream::model
