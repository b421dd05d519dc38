#include "runtime/jit_warmup.hpp"

#include <cstdint>

#include "runtime/device.hpp"
#include "runtime/instance.hpp"
#include "runtime/vk_error.hpp"

namespace longstream::vk {

bool jit_warmup_helps(const DeviceCaps& caps) {
  if (caps.driver_id != VK_DRIVER_ID_MESA_LLVMPIPE) return false;
  if (env_flag("MESA_SHADER_CACHE_DISABLE") || env_flag("MESA_GLSL_CACHE_DISABLE")) return false;
  return env_flag("LONGSTREAM_JIT_WARMUP");
}

JitWarmup::JitWarmup(const Device& real) {
  device_ = real.create_sibling();
  try {
    vkGetDeviceQueue(device_, real.caps().compute_queue_family, 0, &queue_);
    texel_set_layout_ = create_texel_set_layout(device_);
    layout_ = create_pipeline_layout(device_, texel_set_layout_);
    VkCommandPoolCreateInfo pi{VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO};
    pi.flags = VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT;
    pi.queueFamilyIndex = real.caps().compute_queue_family;
    check(vkCreateCommandPool(device_, &pi, nullptr, &pool_), "vkCreateCommandPool");
    VkCommandBufferAllocateInfo ai{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
    ai.commandPool = pool_;
    ai.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
    ai.commandBufferCount = 1;
    check(vkAllocateCommandBuffers(device_, &ai, &cmd_), "vkAllocateCommandBuffers");
    VkFenceCreateInfo fi{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
    check(vkCreateFence(device_, &fi, nullptr, &fence_), "vkCreateFence");
    make_texel_set();
  } catch (...) {
    release();
    throw;
  }
}

JitWarmup::~JitWarmup() { release(); }

void JitWarmup::make_texel_set() {
  VkBufferCreateInfo bi{VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO};
  bi.size = 16;
  bi.usage = VK_BUFFER_USAGE_UNIFORM_TEXEL_BUFFER_BIT;
  check(vkCreateBuffer(device_, &bi, nullptr, &texel_buffer_), "vkCreateBuffer");
  VkMemoryRequirements req;
  vkGetBufferMemoryRequirements(device_, texel_buffer_, &req);
  VkMemoryAllocateInfo ai{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
  ai.allocationSize = req.size;
  while (ai.memoryTypeIndex < 32 && !(req.memoryTypeBits & (1u << ai.memoryTypeIndex))) ++ai.memoryTypeIndex;
  check(vkAllocateMemory(device_, &ai, nullptr, &texel_memory_), "vkAllocateMemory");
  check(vkBindBufferMemory(device_, texel_buffer_, texel_memory_, 0), "vkBindBufferMemory");
  texel_set_ = std::make_unique<TexelSet>(device_, texel_set_layout_, texel_buffer_, 0, 16);
}

void JitWarmup::release() {  // handles still null are skipped
  if (!device_) return;
  vkDeviceWaitIdle(device_);
  for (auto& [id, m] : modules_) vkDestroyShaderModule(device_, m, nullptr);
  modules_.clear();
  if (fence_) vkDestroyFence(device_, fence_, nullptr);
  texel_set_.reset();
  if (texel_buffer_) vkDestroyBuffer(device_, texel_buffer_, nullptr);
  if (texel_memory_) vkFreeMemory(device_, texel_memory_, nullptr);
  if (pool_) vkDestroyCommandPool(device_, pool_, nullptr);
  if (layout_) vkDestroyPipelineLayout(device_, layout_, nullptr);
  if (texel_set_layout_) vkDestroyDescriptorSetLayout(device_, texel_set_layout_, nullptr);
  vkDestroyDevice(device_, nullptr);
  device_ = VK_NULL_HANDLE;
}

void JitWarmup::compile(const PipelineKey& key) {
  auto it = modules_.find(key.shader);
  if (it == modules_.end()) it = modules_.emplace(key.shader, create_shader_module(device_, key.shader)).first;
  const VkPipeline pipeline = create_compute_pipeline(device_, VK_NULL_HANDLE, layout_, it->second, key);
  try {
    check(vkResetCommandBuffer(cmd_, 0), "vkResetCommandBuffer");
    VkCommandBufferBeginInfo bi{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
    bi.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
    check(vkBeginCommandBuffer(cmd_, &bi), "vkBeginCommandBuffer");
    vkCmdBindPipeline(cmd_, VK_PIPELINE_BIND_POINT_COMPUTE, pipeline);
    const VkDescriptorSet texels = texel_set_->set();
    vkCmdBindDescriptorSets(cmd_, VK_PIPELINE_BIND_POINT_COMPUTE, layout_, 0, 1, &texels, 0, nullptr);
    // No workgroup runs, so the push block's addresses are never read.
    const uint8_t push[kPushConstantBytes] = {};
    vkCmdPushConstants(cmd_, layout_, VK_SHADER_STAGE_COMPUTE_BIT, 0, kPushConstantBytes, push);
    vkCmdDispatch(cmd_, 0, 0, 0);
    check(vkEndCommandBuffer(cmd_), "vkEndCommandBuffer");
    VkSubmitInfo si{VK_STRUCTURE_TYPE_SUBMIT_INFO};
    si.commandBufferCount = 1;
    si.pCommandBuffers = &cmd_;
    check(vkResetFences(device_, 1, &fence_), "vkResetFences");
    check(vkQueueSubmit(queue_, 1, &si, fence_), "vkQueueSubmit");
    check(vkWaitForFences(device_, 1, &fence_, VK_TRUE, UINT64_MAX), "vkWaitForFences");
  } catch (...) {
    vkDestroyPipeline(device_, pipeline, nullptr);
    throw;
  }
  vkDestroyPipeline(device_, pipeline, nullptr);
}

}  // namespace longstream::vk
