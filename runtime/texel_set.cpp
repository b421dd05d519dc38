#include "runtime/texel_set.hpp"

#include "runtime/pipeline.hpp"
#include "runtime/vk_error.hpp"

namespace longstream::vk {

TexelSet::TexelSet(VkDevice device, VkDescriptorSetLayout layout, VkBuffer buffer, VkDeviceSize offset,
                   VkDeviceSize bytes)
    : device_(device) {
  try {
    VkDescriptorPoolSize size{VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER, kTexelBindings};
    VkDescriptorPoolCreateInfo pi{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
    pi.maxSets = 1;
    pi.poolSizeCount = 1;
    pi.pPoolSizes = &size;
    check(vkCreateDescriptorPool(device_, &pi, nullptr, &pool_), "vkCreateDescriptorPool");
    VkBufferViewCreateInfo vi{VK_STRUCTURE_TYPE_BUFFER_VIEW_CREATE_INFO};
    vi.buffer = buffer;
    vi.format = VK_FORMAT_R32G32B32A32_SFLOAT;
    vi.offset = offset;
    vi.range = bytes;
    check(vkCreateBufferView(device_, &vi, nullptr, &view_), "vkCreateBufferView");
    VkDescriptorSetAllocateInfo ai{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO};
    ai.descriptorPool = pool_;
    ai.descriptorSetCount = 1;
    ai.pSetLayouts = &layout;
    check(vkAllocateDescriptorSets(device_, &ai, &set_), "vkAllocateDescriptorSets");
  } catch (...) {
    release();
    throw;
  }
  VkBufferView views[kTexelBindings];
  for (VkBufferView& v : views) v = view_;
  VkWriteDescriptorSet w{VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
  w.dstSet = set_;
  w.descriptorCount = kTexelBindings;
  w.descriptorType = VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER;
  w.pTexelBufferView = views;
  vkUpdateDescriptorSets(device_, 1, &w, 0, nullptr);
}

TexelSet::~TexelSet() { release(); }

void TexelSet::release() {  // the set goes with its pool
  if (view_) vkDestroyBufferView(device_, view_, nullptr);
  if (pool_) vkDestroyDescriptorPool(device_, pool_, nullptr);
  view_ = VK_NULL_HANDLE;
  pool_ = VK_NULL_HANDLE;
}

}  // namespace longstream::vk
