#include "runtime/fragment_timing.hpp"

#include <algorithm>
#include <cstring>
#include <sstream>
#include <vector>

#include "runtime/command_list.hpp"
#include "runtime/device.hpp"
#include "runtime/fragment_choice.hpp"
#include "runtime/memory.hpp"
#include "runtime/pipeline.hpp"
#include "shaders/shader_interface.hpp"

namespace longstream::vk {
namespace {

using Push = shaders::linear_common_push;

shaders::Address raw_address(VkDeviceAddress a) {
  return {static_cast<uint32_t>(a), static_cast<uint32_t>(a >> 32)};  // low word first, as the shader's uvec2
}

// The best of three timed dispatches (after one to warm up), in ms; 0 without timestamps.
double best_ms(const Device& device, const PipelineLibrary& pipelines, VkPipeline pipeline, const Push& push,
               uint32_t groups) {
  constexpr uint32_t kRuns = 4;
  CommandList cmd(device);
  cmd.begin(2 * kRuns);
  for (uint32_t r = 0; r < kRuns; ++r) {
    cmd.timestamp(2 * r);
    cmd.dispatch(pipeline, pipelines.layout(), &push, sizeof(push), groups, 1, 1);
    cmd.timestamp(2 * r + 1);
    cmd.barrier();
  }
  cmd.end();
  cmd.submit_and_wait();
  return cmd.fastest_run_ms(kRuns);
}

}  // namespace

FragmentTiming time_fragments_against_tiled(const Device& device, std::optional<FragmentApi> api,
                                            std::span<const FragmentShape> shapes, uint32_t size) {
  FragmentTiming t;
  const DeviceCaps& caps = device.caps();
  std::ostringstream detail;
  try {
    const CoopmatGemmTiles tiles = choose_coopmat_gemm_tiles(caps, shapes, size, size, size);
    detail << (api ? fragment_api_name(*api) : "emulated") << " " << tiles.describe() << " GEMM " << size << "^3 ";
    if (caps.timestamp_valid_bits == 0) {
      t.detail = detail.str() + "not timed (no timestamps on the compute queue)";
      return t;
    }
    MemoryPool memory(device, MemoryKind::Readback, 16ull * size * size + (1u << 20));
    const size_t n = size_t(size) * size;
    Allocation x = memory.allocate(n * 4), w = memory.allocate(n * 2), y = memory.allocate(n * 4);
    std::vector<float> xs(n, 0.5f);
    std::vector<uint16_t> ws(n, 0x3800);  // 0.5 in f16
    std::memcpy(x.slice().mapped, xs.data(), n * 4);
    std::memcpy(w.slice().mapped, ws.data(), n * 2);
    const shaders::Address ya = raw_address(y.slice().address);
    // Absent operands point at y: with no bias, epilogue, LayerNorm or conv they are never read.
    const Push push{.x = raw_address(x.slice().address), .w = raw_address(w.slice().address), .b = ya, .y = ya,
                    .res = ya, .gamma = ya, .stats = ya, .ln_w = ya, .ln_b = ya, .M = size, .N = size, .K = size,
                    .ldx = size, .ldy = size, .has_bias = 0, .in_w = 0, .in_h = 0, .cin = 0, .out_w = 0, .kernel = 0,
                    .stride_pad = 0};
    PipelineLibrary pipelines(device);
    const FragmentShape f = tiles.fragment;
    const VkPipeline coopmat = pipelines.get(pipeline_key<shaders::linear_coopmat>(
        {.f16w = true, .emu = !api, .khr = api == FragmentApi::Khr},
        {.workgroup_size = tiles.invocations(), .WM = tiles.wm, .WN = tiles.wn, .SGM = tiles.sgm, .SGN = tiles.sgn,
         .BK = tiles.bk, .CM_M = f.m, .CM_N = f.n, .CM_K = f.k, .CM_SG = tiles.lanes},
        caps.subgroup_size_control ? tiles.lanes : 0, true));
    const TiledGemmTiles tt;
    const VkPipeline tiled = pipelines.get(pipeline_key<shaders::linear_tiled>(
        {.f16w = true}, {.workgroup_size = tt.invocations(), .TM = tt.tm, .TN = tt.tn, .BM = tt.bm, .BN = tt.bn, .BK = tt.bk}));
    auto groups = [&](uint32_t bm, uint32_t bn) { return ((size + bm - 1) / bm) * ((size + bn - 1) / bn); };
    t.fragments_ms = best_ms(device, pipelines, coopmat, push, groups(tiles.bm(), tiles.bn()));
    t.tiled_ms = best_ms(device, pipelines, tiled, push, groups(tt.bm, tt.bn));
    t.timed = t.fragments_ms > 0 && t.tiled_ms > 0;
    t.faster = !t.timed || t.fragments_ms < t.tiled_ms;
    detail.precision(3);
    detail << t.fragments_ms << " ms, tiled " << t.tiled_ms << " ms";
    if (!t.timed) detail << " (no usable timestamps)";
  } catch (const std::exception& e) {
    detail << "not timed (" << e.what() << ")";
  }
  t.detail = detail.str();
  return t;
}

}  // namespace longstream::vk
