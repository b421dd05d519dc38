#pragma once
// The pre-norm transformer block every part of the network uses (DINOv2, aggregator
// frame and global blocks, pose-head trunk):
//   x <- x + ls1 * proj(Attn(LN1(x)));  x <- x + ls2 * fc2(GELU(fc1(LN2(x))))
// with optional per-head QK-norm and 2D RoPE, and attention either within each frame or
// over all frames of the call (with a frame mask) or against a KV cache.
#include <functional>
#include <optional>
#include <string>

#include "engine/model/graph_builder.hpp"
#include "graph/ops/attention.hpp"

namespace longstream::model {

struct BlockDims {
  int64_t dim = 0, heads = 0, head_dim = 0, mlp_hidden = 0;
  float norm_eps = 1e-5f;
  bool qk_norm = false;
  float qk_norm_eps = 1e-5f;
};

struct RopeInputs {
  graph::Tensor positions;  // Ints [period, 2]
  graph::Tensor cos_table, sin_table;
  int64_t period = 0;       // tokens per frame
};

// A KV cache the block appends this call's keys and values to (graph/ops/ring_write.hpp's
// layout: rows of k | v, anchor rows then a ring, the place read per run from `slot`).
struct KvAppend {
  graph::Tensor ring, slot;
  int64_t ring_ld = 0, anchor_rows = 0, ring_rows = 0;
  graph::Tensor scales;      // an int8 ring's scales (KvSource::scales)
};

// Where a block's keys and values come from.
struct KvSource {
  graph::Tensor k, v;        // rows of keys / values, head h at columns [h*D, (h+1)*D)
  int64_t ld = 0;            // row stride in elements
  int64_t rows = 0;          // rows the key table may address
  graph::Tensor key_table;   // per-run ranges (invalid: rows [0, rows))
  // Written by the block before attention: in the QK-norm + RoPE kernel where the policy
  // fuses them (fuse-qkv), else by a ring_write pass after it.
  std::optional<KvAppend> append;
  // An int8 cache's scales: f32 [rows, 2 * heads], row r's k head h at column h, its v
  // head h at heads + h (invalid for f32 and f16 caches).
  graph::Tensor scales;
};

struct AttentionPlan {
  bool within_frame = false;  // each frame of `tokens_per_frame` rows attends only itself
  int64_t tokens_per_frame = 0;
  graph::ops::AttentionMask mask = graph::ops::AttentionMask::None;  // global attention
  int64_t window = 0;
  graph::Tensor visible;      // FrameTable
  int64_t visible_cols = 0;
  // Streaming: given the block's fused qkv ([tokens, 3C]), say where attention reads keys
  // and values from and which cache this call's keys and values are appended to.
  std::function<KvSource(const graph::Tensor& qkv)> kv_source;
};

graph::Tensor transformer_block(GraphBuilder& b, const std::string& prefix, const BlockDims& dims,
                                const graph::Tensor& x, const RopeInputs* rope, const AttentionPlan& plan);

}  // namespace longstream::model
