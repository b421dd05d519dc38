#include "graph/ops/attention.hpp"

#include <cmath>
#include <stdexcept>

#include "graph/kernel_choice.hpp"

namespace longstream::graph::ops {

std::vector<uint32_t> key_table(const std::vector<std::pair<uint32_t, uint32_t>>& ranges) {
  if (ranges.size() > kMaxKeyRanges) throw std::invalid_argument("key table: too many ranges");
  std::vector<uint32_t> t(1 + 2 * kMaxKeyRanges, 0);
  t[0] = static_cast<uint32_t>(ranges.size());
  for (size_t i = 0; i < ranges.size(); ++i) {
    t[1 + 2 * i] = ranges[i].first;
    t[2 + 2 * i] = ranges[i].second;
  }
  return t;
}

Tensor attention(Graph& g, const AttentionArgs& a) {
  const int64_t D = a.head_dim, width = a.heads * D;
  if (D % 4 != 0 || D > 256) throw std::invalid_argument("attention: head_dim must be a multiple of 4, at most 256");
  const int64_t q_ld = a.q_ld ? a.q_ld : width, kv_ld = a.kv_ld ? a.kv_ld : width;
  if (q_ld % 4 || kv_ld % 4) throw std::invalid_argument("attention: row strides must be multiples of 4");
  Tensor out = a.out.valid() ? a.out : g.transient(Shape{a.queries, width});
  const int64_t out_ld = a.out_ld ? a.out_ld : width;
  Tensor table = a.key_table.valid()
                     ? a.key_table
                     : g.constant_u32("keys", key_table({{0u, static_cast<uint32_t>(a.kv_rows)}}));
  if (a.mask == AttentionMask::FrameTable && !a.visible.valid()) throw std::invalid_argument("attention: needs a visibility table");
  Node node;
  node.label = "attention";
  node.pipeline = {"attention", {64, static_cast<uint32_t>(D), static_cast<uint32_t>(a.mask)}};
  node.addresses = {a.q, a.k, a.v, out, table, a.visible.valid() ? a.visible : table};
  auto u = [](int64_t v) { return static_cast<uint32_t>(v); };
  node.scalar(u(a.queries)).scalar(u(a.heads)).scalar(u(q_ld)).scalar(u(kv_ld)).scalar(u(out_ld));
  node.scalar(u(a.q_per_frame)).scalar(u(a.k_per_frame)).scalar(u(a.q_frame_offset)).scalar(u(a.window));
  node.scalar(u(a.visible_cols)).scalar(a.scale != 0 ? a.scale : float(1.0 / std::sqrt(double(D))));
  Tensor qs = a.q, ks = a.k, vs = a.v, os = out;
  qs.shape = Shape{(a.queries - 1) * q_ld + width};
  ks.shape = vs.shape = Shape{(a.kv_rows - 1) * kv_ld + width};
  os.shape = Shape{(a.queries - 1) * out_ld + width};
  node.reads = {qs, ks, vs, table};
  if (a.visible.valid()) node.reads.push_back(a.visible);
  node.writes = {os};
  node.flops = 4.0 * double(a.queries) * double(a.kv_rows) * double(width);
  split_groups(static_cast<uint64_t>(a.queries * a.heads), 64, node.groups);
  g.add(std::move(node));
  return out;
}

}  // namespace longstream::graph::ops
