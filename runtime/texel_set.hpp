#pragma once
// One descriptor set that views a buffer range as RGBA32F texels at every binding of the
// texel set layout (pipeline.hpp), for kernels that must be bound one without reading
// through it in a given dispatch shape (the load probe, the JIT warm-up); owns its pool and view.
#include <vulkan/vulkan.h>

namespace longstream::vk {

class TexelSet {
 public:
  TexelSet(VkDevice device, VkDescriptorSetLayout layout, VkBuffer buffer, VkDeviceSize offset, VkDeviceSize bytes);
  ~TexelSet();
  TexelSet(const TexelSet&) = delete;
  TexelSet& operator=(const TexelSet&) = delete;

  VkDescriptorSet set() const { return set_; }

 private:
  void release();
  VkDevice device_;
  VkDescriptorPool pool_ = VK_NULL_HANDLE;
  VkBufferView view_ = VK_NULL_HANDLE;
  VkDescriptorSet set_ = VK_NULL_HANDLE;
};

}  // namespace longstream::vk
