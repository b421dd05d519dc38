#include "runtime/load_timing.hpp"

#include <algorithm>
#include <cstring>
#include <sstream>
#include <vector>

#include "runtime/command_list.hpp"
#include "runtime/device.hpp"
#include "runtime/memory.hpp"
#include "runtime/pipeline.hpp"
#include "runtime/texel_set.hpp"
#include "runtime/vk_error.hpp"
#include "shaders/shader_interface.hpp"

namespace longstream::vk {
namespace {

constexpr uint32_t kLanes = 1024, kWorkgroup = 64;

shaders::Address raw_address(VkDeviceAddress a) { return {static_cast<uint32_t>(a), static_cast<uint32_t>(a >> 32)}; }

// The best of three timed dispatches (after one to warm up), in ms; 0 without timestamps.
double best_ms(const Device& device, const PipelineLibrary& pipelines, VkPipeline pipeline,
               const shaders::load_probe_push& push, VkDescriptorSet set) {
  constexpr uint32_t kRuns = 4;
  CommandList cmd(device);
  cmd.begin(2 * kRuns);
  if (set) cmd.bind_set(pipelines.layout(), set);
  for (uint32_t r = 0; r < kRuns; ++r) {
    cmd.timestamp(2 * r);
    cmd.dispatch(pipeline, pipelines.layout(), &push, sizeof(push), kLanes / kWorkgroup, 1, 1);
    cmd.timestamp(2 * r + 1);
    cmd.barrier();
  }
  cmd.end();
  cmd.submit_and_wait();
  return cmd.fastest_run_ms(kRuns);
}


}  // namespace

LoadTiming time_texel_against_address_loads(const Device& device, bool int64, uint32_t words) {
  LoadTiming t;
  const DeviceCaps& caps = device.caps();
  // One texel view covers the whole probe buffer: keep it within maxTexelBufferElements
  // (SwiftShader: 65,536 texels), in whole texels of 4 floats.
  const uint64_t fit = uint64_t(caps.max_texel_buffer_elements) * 4 / kLanes / 4 * 4;
  words = uint32_t(std::min<uint64_t>(words, fit));
  std::ostringstream detail;
  detail << kLanes << " lanes x " << words << " floats: ";
  if (words < 16) {
    t.detail = detail.str() + "not timed (maxTexelBufferElements " + std::to_string(caps.max_texel_buffer_elements) +
               " is too small for the probe)";
    return t;
  }
  try {
    if (caps.timestamp_valid_bits == 0) {
      t.detail = detail.str() + "not timed (no timestamps on the compute queue)";
      return t;
    }
    const VkDeviceSize bytes = VkDeviceSize(kLanes) * words * 4;
    MemoryPool memory(device, MemoryKind::Readback, bytes + kLanes * 4 + (1u << 20));
    Allocation x = memory.allocate(bytes), y = memory.allocate(kLanes * 4);
    std::memset(x.slice().mapped, 0, bytes);
    const shaders::load_probe_push push{.x = raw_address(x.slice().address), .y = raw_address(y.slice().address),
                                        .n = words};
    PipelineLibrary pipelines(device);
    const VkPipeline address = pipelines.get(
        pipeline_key<shaders::load_probe>({.noint64 = !int64, .texel = false}, {.workgroup_size = kWorkgroup}));
    const VkPipeline texel = pipelines.get(
        pipeline_key<shaders::load_probe>({.noint64 = !int64, .texel = true}, {.workgroup_size = kWorkgroup}));
    TexelSet set(device.handle(), pipelines.texel_set_layout(), x.slice().buffer, x.slice().offset, bytes);
    t.address_ms = best_ms(device, pipelines, address, push, VK_NULL_HANDLE);
    t.texel_ms = best_ms(device, pipelines, texel, push, set.set());
    t.timed = t.address_ms > 0 && t.texel_ms > 0;
    t.texel_faster = t.timed && t.texel_ms < t.address_ms;
    detail.precision(3);
    detail << (int64 ? "64-bit" : "2x32-bit") << " address loads " << t.address_ms << " ms, texel fetches " << t.texel_ms
           << " ms";
    if (!t.timed) detail << " (no usable timestamps)";
  } catch (const std::exception& e) {
    detail << "not timed (" << e.what() << ")";
  }
  t.detail = detail.str();
  return t;
}

}  // namespace longstream::vk
