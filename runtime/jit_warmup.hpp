#pragma once
// llvmpipe (Mesa's lavapipe, Mesa 22.3 here) turns a pipeline into machine code lazily: at
// its first dispatch, on the one thread that runs the device's queue, not in
// vkCreateComputePipelines (which only translates SPIR-V to NIR, ~5 % of the time). So
// creating pipelines in parallel alone would not help. Mesa keeps the machine code in its
// on-disk shader cache ($XDG_CACHE_HOME/mesa_shader_cache), keyed by the shader and not by
// the device, and a second logical device has its own queue: a JitWarmup is such a device,
// and dispatching a pipeline there with zero workgroups compiles it on the calling worker.
// When the real device first dispatches the same pipeline, llvmpipe finds the code in the
// cache. A miss (the cache write, asynchronous in Mesa, not done yet; the cache disabled)
// only means the real device compiles it itself, as before: the machine code and results
// are the same either way.
#include <vulkan/vulkan.h>

#include <map>
#include <memory>

#include "runtime/pipeline.hpp"
#include "runtime/texel_set.hpp"

namespace longstream::vk {

class Device;
struct DeviceCaps;

// Whether the pipeline library uses JitWarmups: only where asked (LONGSTREAM_JIT_WARMUP=1),
// on llvmpipe with Mesa's shader cache on (MESA_SHADER_CACHE_DISABLE unset). Off by default:
// on this 2-core machine under other load it halved a cold first frame once and lost to the
// serial start in another run (docs/performance.md, "First frame"): Mesa writes its cache
// asynchronously, so under load the real device may miss and compile again, and a
// warm start pays each warm-up's SPIR-V translation twice.
bool jit_warmup_helps(const DeviceCaps& caps);

class JitWarmup {
 public:
  explicit JitWarmup(const Device& device);
  ~JitWarmup();
  JitWarmup(const JitWarmup&) = delete;
  JitWarmup& operator=(const JitWarmup&) = delete;

  // Creates the key's pipeline on this device, dispatches it with no workgroups, waits and
  // destroys it again (the compiled code stays in Mesa's cache).
  void compile(const PipelineKey& key);

 private:
  void release();
  // A texel set for the kernels that declare one (a 16-byte view: no workgroup reads it).
  void make_texel_set();

  VkDevice device_ = VK_NULL_HANDLE;
  VkQueue queue_ = VK_NULL_HANDLE;
  VkDescriptorSetLayout texel_set_layout_ = VK_NULL_HANDLE;
  VkPipelineLayout layout_ = VK_NULL_HANDLE;
  VkCommandPool pool_ = VK_NULL_HANDLE;
  VkCommandBuffer cmd_ = VK_NULL_HANDLE;
  VkFence fence_ = VK_NULL_HANDLE;
  VkBuffer texel_buffer_ = VK_NULL_HANDLE;
  VkDeviceMemory texel_memory_ = VK_NULL_HANDLE;
  std::unique_ptr<TexelSet> texel_set_;
  std::map<shaders::ShaderId, VkShaderModule> modules_;
};

}  // namespace longstream::vk
