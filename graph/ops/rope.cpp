#include "graph/ops/rope.hpp"

#include <stdexcept>

#include "graph/workgroups.hpp"

namespace longstream::graph::ops {

void qk_norm_rope(Graph& g, const QkNormRopeArgs& a) {
  const bool ring = a.ring.valid();
  if (!a.norm && !a.rope && !ring) return;
  const int64_t C = a.heads * a.head_dim;
  if (a.head_dim % 4 || a.head_dim > 256) throw std::invalid_argument("qk_norm_rope: head_dim");
  if (a.qkv.shape.last() != 3 * C) throw std::invalid_argument("qk_norm_rope: qkv " + a.qkv.shape.str());
  if (a.norm && !(a.q_gamma.valid() && a.q_beta.valid() && a.k_gamma.valid() && a.k_beta.valid()))
    throw std::invalid_argument("qk_norm_rope: norm needs q/k gamma and beta");
  if (a.rope && !(a.positions.valid() && a.cos_table.valid() && a.sin_table.valid() && a.position_period > 0))
    throw std::invalid_argument("qk_norm_rope: rope needs positions and tables");
  if (ring) {
    if (a.ring.dtype == DType::I8 &&
        (!a.ring_scales.valid() || a.ring_scales.numel() < (a.anchor_rows + a.ring_rows) * 2 * a.heads))
      throw std::invalid_argument("qk_norm_rope: an int8 ring needs scales [rows, 2 * heads]");
    if (!a.slot.valid() || a.ring_ld < 2 * C || a.ring_rows < a.tokens || a.anchor_rows < a.tokens ||
        uint64_t(a.anchor_rows + a.ring_rows) * uint64_t(a.ring_ld) > uint64_t(a.ring.numel()))
      throw std::invalid_argument("qk_norm_rope: ring " + a.ring.shape.str() + " does not hold " +
                                  std::to_string(a.anchor_rows) + " + " + std::to_string(a.ring_rows) + " rows of " +
                                  std::to_string(a.ring_ld) + " (k | v of " + std::to_string(C) + ") with a slot");
  }
  Node node;
  node.label = ring ? "qk_norm_rope_ring" : "qk_norm_rope";
  using S = shaders::qk_norm_rope;
  node.pipeline = vk::pipeline_key<S>(
      {.f16ring = ring && a.ring.dtype == DType::F16, .i8ring = ring && a.ring.dtype == DType::I8},
      {.workgroup_size = 64, .D = static_cast<uint32_t>(a.head_dim), .NORM = a.norm ? 1u : 0u, .ROPE = a.rope ? 1u : 0u,
       .RING = ring ? 1u : 0u});
  const Tensor& none = a.qkv;  // stands in for absent tables (never read)
  auto u = [](int64_t v) { return static_cast<uint32_t>(v); };
  node.set_push(S::Push{.qkv = node.address(a.qkv),
                        .q_gamma = node.address(a.norm ? a.q_gamma : none),
                        .q_beta = node.address(a.norm ? a.q_beta : none),
                        .k_gamma = node.address(a.norm ? a.k_gamma : none),
                        .k_beta = node.address(a.norm ? a.k_beta : none),
                        .positions = node.address(a.rope ? a.positions : none),
                        .cos_table = node.address(a.rope ? a.cos_table : none),
                        .sin_table = node.address(a.rope ? a.sin_table : none),
                        .ring = node.address(ring ? a.ring : none),
                        .slot = node.address(ring ? a.slot : none),
                        .ring_scales = node.address(ring && a.ring.dtype == DType::I8 ? a.ring_scales : none),
                        .tokens = u(a.tokens),
                        .heads = u(a.heads),
                        .ld = u(3 * C),
                        .part_stride = u(C),
                        .pos_period = u(a.rope ? a.position_period : 1),
                        .eps = a.eps,
                        .ring_ld = u(a.ring_ld),
                        .anchor_rows = u(a.anchor_rows),
                        .ring_rows = u(ring ? a.ring_rows : 1)});
  Tensor span = a.qkv;
  span.shape = Shape{a.tokens * 3 * C};
  node.reads = {span};
  if (a.norm) node.reads.insert(node.reads.end(), {a.q_gamma, a.q_beta, a.k_gamma, a.k_beta});
  if (a.rope) node.reads.insert(node.reads.end(), {a.positions, a.cos_table, a.sin_table});
  node.writes = {span};
  if (ring) {
    node.reads.push_back(a.slot);
    node.writes.push_back(a.ring);
    if (a.ring.dtype == DType::I8) node.writes.push_back(a.ring_scales);
  }
  split_groups(static_cast<uint64_t>(a.tokens * a.heads * (ring ? 3 : 2)), 64, node.groups);
  g.add(std::move(node));
}

}  // namespace longstream::graph::ops
