#include "engine/model/transformer_block.hpp"

#include <cmath>

#include "graph/ops/layer_norm_linear.hpp"
#include "graph/ops/linear.hpp"
#include "graph/ops/ring_write.hpp"
#include "graph/ops/rope.hpp"

namespace longstream::model {

namespace ops = graph::ops;
using graph::Shape;
using graph::Tensor;

Tensor transformer_block(GraphBuilder& b, const std::string& prefix, const BlockDims& d, const Tensor& x,
                         const RopeInputs* rope, const AttentionPlan& plan) {
  auto& g = b.graph();
  const int64_t C = d.dim, T = x.numel() / C;
  auto p = [&](const std::string& s) { return prefix + "." + s; };

  Tensor qkv = ops::layer_norm_linear(g, x, {b.w(p("norm1.weight")), b.w(p("norm1.bias")), d.norm_eps},
                                      b.w(p("attn.qkv.weight")), b.w(p("attn.qkv.bias")));
  KvSource kv;
  const bool cached = !plan.within_frame && plan.kv_source;
  if (cached) kv = plan.kv_source(qkv);
  const bool rotate = d.qk_norm || rope;
  const bool fused_append = kv.append && rotate && g.policy().fuse_qkv;
  if (rotate) {
    ops::QkNormRopeArgs a;
    a.qkv = qkv;
    a.tokens = T;
    a.heads = d.heads;
    a.head_dim = d.head_dim;
    a.norm = d.qk_norm;
    if (d.qk_norm) {
      a.q_gamma = b.w(p("attn.q_norm.weight"));
      a.q_beta = b.w(p("attn.q_norm.bias"));
      a.k_gamma = b.w(p("attn.k_norm.weight"));
      a.k_beta = b.w(p("attn.k_norm.bias"));
      a.eps = d.qk_norm_eps;
    }
    if (rope) {
      a.rope = true;
      a.positions = rope->positions;
      a.cos_table = rope->cos_table;
      a.sin_table = rope->sin_table;
      a.position_period = rope->period;
    }
    if (fused_append) {
      a.ring = kv.append->ring;
      a.slot = kv.append->slot;
      a.ring_ld = kv.append->ring_ld;
      a.anchor_rows = kv.append->anchor_rows;
      a.ring_rows = kv.append->ring_rows;
      a.ring_scales = kv.append->scales;
    }
    ops::qk_norm_rope(g, a);
  }
  if (kv.append && !fused_append) {
    Tensor k = qkv;
    k.offset += uint64_t(C) * 4;
    ops::ring_write(g, {.src = k, .rows = T, .cols = 2 * C, .src_ld = 3 * C, .ring = kv.append->ring,
                        .ring_ld = kv.append->ring_ld, .anchor_rows = kv.append->anchor_rows,
                        .ring_rows = kv.append->ring_rows, .slot = kv.append->slot, .scales = kv.append->scales,
                        .head_dim = d.head_dim});
  }

  auto q_of = [&](const Tensor& rows) { return rows; };
  auto k_of = [&](const Tensor& rows) { Tensor t = rows; t.offset += uint64_t(C) * 4; return t; };
  auto v_of = [&](const Tensor& rows) { Tensor t = rows; t.offset += uint64_t(2 * C) * 4; return t; };
  Tensor attn = g.transient(Shape{T, C});
  ops::AttentionArgs a;
  a.heads = d.heads;
  a.head_dim = d.head_dim;
  a.q_ld = 3 * C;
  if (plan.within_frame) {
    const int64_t P = plan.tokens_per_frame;
    for (int64_t f = 0; f < T / P; ++f) {
      Tensor rows = qkv.rows(f * P, P);
      a.q = q_of(rows);
      a.k = k_of(rows);
      a.v = v_of(rows);
      a.kv_ld = 3 * C;
      a.queries = P;
      a.kv_rows = P;
      a.out = attn.rows(f * P, P);
      ops::attention(g, a);
    }
  } else {
    a.q = q_of(qkv);
    a.queries = T;
    a.out = attn;
    if (cached) {
      a.k = kv.k;
      a.v = kv.v;
      a.kv_ld = kv.ld;
      a.kv_rows = kv.rows;
      a.key_table = kv.key_table;
      if (kv.scales.valid()) {
        a.k_scale = a.v_scale = kv.scales;
        a.v_scale.offset += uint64_t(d.heads) * 4;
        a.scale_ld = 2 * d.heads;
      }
    } else {
      a.k = k_of(qkv);
      a.v = v_of(qkv);
      a.kv_ld = 3 * C;
      a.kv_rows = T;
    }
    a.mask = plan.mask;
    a.q_per_frame = a.k_per_frame = plan.tokens_per_frame ? plan.tokens_per_frame : 1;
    a.window = plan.window;
    a.visible = plan.visible;
    a.visible_cols = plan.visible_cols;
    ops::attention(g, a);
  }

  Tensor x1 = ops::linear(g, attn, b.w(p("attn.proj.weight")), b.w(p("attn.proj.bias")),
                          {.epilogue = ops::Epilogue::ResidualScale, .residual = x, .gamma = b.w(p("ls1.gamma"))});
  Tensor m = ops::layer_norm_linear(g, x1, {b.w(p("norm2.weight")), b.w(p("norm2.bias")), d.norm_eps},
                                    b.w(p("mlp.fc1.weight")), b.w(p("mlp.fc1.bias")), {.epilogue = ops::Epilogue::Gelu});
  return ops::linear(g, m, b.w(p("mlp.fc2.weight")), b.w(p("mlp.fc2.bias")),
                     {.epilogue = ops::Epilogue::ResidualScale, .residual = x1, .gamma = b.w(p("ls2.gamma"))});
}

}  // namespace longstream::model
