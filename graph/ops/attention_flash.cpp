#include "graph/ops/attention_flash.hpp"

#include <algorithm>
#include <numeric>
#include <stdexcept>
#include <string>
#include <vector>

#include "graph/workgroups.hpp"
#include "runtime/device.hpp"
#include "runtime/fragment_choice.hpp"

namespace longstream::graph::ops {
namespace {

uint32_t round_up(uint32_t v, uint32_t to) { return (v + to - 1) / to * to; }

// The shared arrays of attention_flash.comp, in bytes.
uint32_t shared_bytes(const FlashTiling& t) {
  const uint32_t bq = t.subgroups * t.m;
  return 2 * bq * t.padded_dim            // q_sh (f16)
         + 2 * 2 * t.tile_keys * t.padded_dim  // k_sh, v_sh (f16)
         + (4 + 2) * bq * t.tile_keys     // s_sh (f32), p_sh (f16)
         + 3 * 4 * bq                     // m_sh, l_sh, corr_sh
         + 2 * 4 * t.tile_keys;           // tile_row, tile_frame
}

}  // namespace

FlashTiling flash_tiling(const vk::DeviceCaps& caps, const vk::FragmentShape& fragments, uint32_t head_dim) {
  FlashTiling t;
  t.m = fragments.m, t.n = fragments.n, t.k = fragments.k;
  t.lanes = caps.subgroup_size;
  const uint32_t side = std::lcm(t.n, t.k);
  t.padded_dim = round_up(head_dim, side);
  // 32-key tiles (at least one fragment side) and up to 4 query fragments per workgroup,
  // fewer where the tiles would not fit 48 KiB (the common default) or the device's limit.
  const uint32_t budget = std::min<uint32_t>(caps.max_shared_memory, 48 * 1024);
  t.tile_keys = round_up(32, side);
  for (t.subgroups = 4; t.subgroups > 1; t.subgroups /= 2)
    if (shared_bytes(t) <= budget && t.subgroups * t.lanes <= caps.max_workgroup_invocations) break;
  t.shared_bytes = shared_bytes(t);
  if (t.shared_bytes > budget || t.lanes * t.subgroups > caps.max_workgroup_invocations)
    throw std::invalid_argument("attention=flash: head_dim " + std::to_string(head_dim) + " needs " +
                                std::to_string(t.shared_bytes) + " bytes of shared memory, over " + std::to_string(budget));
  return t;
}

void set_flash_attention_kernel(const Graph& g, uint32_t head_dim, uint32_t mask, int64_t queries, int64_t heads,
                                DType kv_dtype, bool emulated, Node& node) {
  const auto& caps = g.device().caps();
  // Among the fragments the policy allows (those that passed the start-up self-test, or the
  // emulation's), the shape that pads queries and the head dimension least.
  const std::vector<vk::FragmentShape> shapes = g.policy().fragments(emulated);
  const FlashTiling t =
      flash_tiling(caps, vk::choose_fragment_shape(shapes, static_cast<uint64_t>(queries), head_dim, head_dim), head_dim);
  const uint32_t wg = t.subgroups * t.lanes;
  const bool khr = !emulated && g.policy().fragment_api() == vk::FragmentApi::Khr;
  // Lanes are pinned to the size the fragments were built for (every lane of a full subgroup).
  node.pipeline = vk::pipeline_key<shaders::attention_flash>(
      {.emu = emulated, .khr = khr, .f16kv = kv_dtype == DType::F16, .i8kv = kv_dtype == DType::I8},
      {.workgroup_size = wg, .D = head_dim, .MASK = mask, .DP = t.padded_dim, .BK = t.tile_keys, .NSG = t.subgroups,
       .CM_M = t.m, .CM_N = t.n, .CM_K = t.k, .CM_SG = t.lanes},
      caps.subgroup_size_control ? t.lanes : 0, true);
  const uint64_t blocks = (static_cast<uint64_t>(queries) + t.subgroups * t.m - 1) / (t.subgroups * t.m);
  split_groups(blocks * static_cast<uint64_t>(heads) * wg, wg, node.groups);
  node.choice = std::string(emulated ? "emulated" : khr ? "khr" : "nv") + " " + std::to_string(t.m) + "x" +
                std::to_string(t.n) + "x" + std::to_string(t.k) + " " + std::to_string(t.subgroups) + " query fragments, " +
                std::to_string(t.tile_keys) + "-key tiles";
}

}  // namespace longstream::graph::ops
