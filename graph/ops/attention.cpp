#include "graph/ops/attention.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <stdexcept>
#include <string>

#include "graph/ops/attention_flash.hpp"
#include "graph/workgroups.hpp"
#include "runtime/device.hpp"

namespace longstream::graph::ops {

namespace {

using vk::AttentionKernel;

// The policy's kernel: attention_lanes.comp (K/V rows shared by the lanes of a subgroup)
// on CPU devices, attention_tiled.comp (workgroup per query block, K/V tiles in shared
// memory) on GPUs, attention.comp (one invocation per query) where neither applies;
// attention_flash.comp (cooperative matrices, attention_flash.hpp) where the policy says.
// Lanes serves only shapes whose rows split into 64-bit loads over the lanes; other
// shapes take the simple kernel.
AttentionKernel attention_kernel(const Graph& g, const AttentionArgs& a, int64_t kv_ld) {
  AttentionKernel k = g.policy().attention;
  if (k == AttentionKernel::Lanes) {
    const uint32_t lanes = g.device().caps().subgroup_size;
    const int64_t per_load = 8 / int64_t(element_size(a.k.dtype));  // values per 64-bit load
    const bool fits = lanes >= 2 && lanes <= 64 && a.head_dim % (per_load * lanes) == 0 && kv_ld % per_load == 0 &&
                      a.k.offset % 8 == 0 && a.v.offset % 8 == 0;
    if (!fits) k = AttentionKernel::Simple;
  }
  return k;
}

}  // namespace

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
  if (a.k.dtype != a.v.dtype) throw std::invalid_argument("attention: k and v must have the same dtype");
  if (a.q.dtype != DType::F32) throw std::invalid_argument("attention: q must be f32");
  // An f16 K/V (the --kv-dtype f16 cache) selects each kernel's f16kv variant, an int8 one
  // (--kv-dtype int8) its i8kv variant, which reads the scales.
  const bool kv_f16 = a.k.dtype == DType::F16, kv_i8 = a.k.dtype == DType::I8;
  if (kv_i8 && (!a.k_scale.valid() || !a.v_scale.valid() || a.scale_ld < a.heads))
    throw std::invalid_argument("attention: int8 K/V need their scales (k_scale, v_scale, scale_ld >= heads)");
  Node node;
  node.label = "attention";
  const uint32_t d = static_cast<uint32_t>(D), mask = static_cast<uint32_t>(a.mask);
  const AttentionKernel kernel = attention_kernel(g, a, kv_ld);
  if (kernel == AttentionKernel::Simple) {
    node.pipeline =
        vk::pipeline_key<shaders::attention>({.f16kv = kv_f16, .i8kv = kv_i8}, {.workgroup_size = 64, .D = d, .MASK = mask});
    split_groups(static_cast<uint64_t>(a.queries * a.heads), 64, node.groups);
  } else if (kernel == AttentionKernel::Lanes) {
    // Queries per lane: more share each K/V load (at 407 x 19536 keys, d 64: 1 -> 9, 2 -> 14,
    // 4 -> 26, 8 -> 35 GFLOP/s on lavapipe) but the per-lane q and output arrays
    // (2 * ql * head_dim floats) make pipelines slower to build (d 64: ~0.5 s at 2, ~2 s at
    // 4, ~5 s at 8); 512 floats is the compromise. Blocks of 8 keys.
    const uint32_t lanes = g.device().caps().subgroup_size, wg = 64, kb = 8;
    const uint32_t ql = static_cast<uint32_t>(std::clamp<int64_t>(256 / D, 1, 8));
    node.pipeline = vk::pipeline_key<shaders::attention_lanes>(
        {.f16kv = kv_f16, .i8kv = kv_i8, .noint64 = !g.policy().int64},
        {.workgroup_size = wg, .D = d, .MASK = mask, .SG = lanes, .QL = ql, .KB = kb},
        g.device().caps().subgroup_size_control ? lanes : 0);
    const uint64_t blocks = (static_cast<uint64_t>(a.queries) + lanes * ql - 1) / (lanes * ql);
    split_groups(blocks * static_cast<uint64_t>(a.heads) * lanes, wg, node.groups);
  } else if (kernel == AttentionKernel::Flash || kernel == AttentionKernel::FlashEmulated) {
    set_flash_attention_kernel(g, d, mask, a.queries, a.heads, a.k.dtype, kernel == AttentionKernel::FlashEmulated,
                               node);
  } else {
    // T invocations per query (a power of 2 up to 8 that leaves each a whole number of
    // vec4s and fits a subgroup), 128 per workgroup; the K and V tiles take at most half
    // the shared memory, at most 32 keys (8 with T = 1, whose unrolled tile loop would
    // otherwise be huge: it is the fallback for GPUs without subgroup shuffles).
    const auto& caps = g.device().caps();
    uint32_t t = 1;
    if (kernel == AttentionKernel::Tiled)
      while (t < 8 && (d / 4) % (2 * t) == 0 && 2 * t <= caps.min_subgroup_size) t *= 2;
    const uint32_t wg = t == 1 ? 64 : 128, bq = wg / t;
    const uint64_t shared_budget = std::min<uint64_t>(caps.max_shared_memory, 32768) / 2;
    const uint32_t bk = static_cast<uint32_t>(std::clamp<uint64_t>(shared_budget / (8 * D + 4), 1, t == 1 ? 8 : 32));
    node.pipeline = vk::pipeline_key<shaders::attention_tiled>(
        {.nosg = kernel == AttentionKernel::TiledNoSubgroups, .f16kv = kv_f16, .i8kv = kv_i8},
        {.workgroup_size = wg, .D = d, .MASK = mask, .BQ = bq, .BK = bk, .T = t});
    const uint64_t blocks = (static_cast<uint64_t>(a.queries) + bq - 1) / bq;
    split_groups(blocks * static_cast<uint64_t>(a.heads) * wg, wg, node.groups);
  }
  auto u = [](int64_t v) { return static_cast<uint32_t>(v); };
  node.set_push(shaders::attention_common_push{.q = node.address(a.q),
                                               .k = node.address(a.k),
                                               .v = node.address(a.v),
                                               .o = node.address(out),
                                               .key_table = node.address(table),
                                               .visible = node.address(a.visible.valid() ? a.visible : table),
                                               .k_scale = node.address(kv_i8 ? a.k_scale : table),
                                               .v_scale = node.address(kv_i8 ? a.v_scale : table),
                                               .Tq = u(a.queries),
                                               .heads = u(a.heads),
                                               .q_ld = u(q_ld),
                                               .kv_ld = u(kv_ld),
                                               .out_ld = u(out_ld),
                                               .q_per_frame = u(a.q_per_frame),
                                               .k_per_frame = u(a.k_per_frame),
                                               .q_frame_offset = u(a.q_frame_offset),
                                               .window = u(a.window),
                                               .visible_cols = u(a.visible_cols),
                                               .scale_ld = u(kv_i8 ? a.scale_ld : 0),
                                               .scale = a.scale != 0 ? a.scale : float(1.0 / std::sqrt(double(D)))});
  Tensor qs = a.q, ks = a.k, vs = a.v, os = out;  // the extents read and written (hazards)
  qs.shape = Shape{(a.queries - 1) * q_ld + width};
  ks.shape = vs.shape = Shape{(a.kv_rows - 1) * kv_ld + width};
  os.shape = Shape{(a.queries - 1) * out_ld + width};
  node.reads = {qs, ks, vs, table};
  if (a.visible.valid()) node.reads.push_back(a.visible);
  if (kv_i8) {
    Tensor kss = a.k_scale, vss = a.v_scale;
    kss.shape = vss.shape = Shape{(a.kv_rows - 1) * a.scale_ld + a.heads};
    node.reads.insert(node.reads.end(), {kss, vss});
  }
  node.writes = {os};
  node.flops = 4.0 * double(a.queries) * double(a.kv_rows) * double(width);
  node.bytes_moved = double(qs.bytes() + ks.bytes() + vs.bytes() + os.bytes());
  g.add(std::move(node));
  return out;
}

}  // namespace longstream::graph::ops
