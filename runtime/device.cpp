#include "runtime/device.hpp"

#include <cstdlib>
#include <vector>

#include "runtime/vk_error.hpp"

namespace longstream::vk {

Device::Device(DeviceOptions options) {
  instance_ = std::make_unique<Instance>(InstanceOptions{options.validation});
  std::string selector = options.selector;
  if (selector.empty())
    if (const char* env = std::getenv("LONGSTREAM_DEVICE")) selector = env;
  auto devices = query_devices(instance_->handle());
  caps_ = choose_device(devices, selector);
  uint32_t count = 0;
  vkEnumeratePhysicalDevices(instance_->handle(), &count, nullptr);
  std::vector<VkPhysicalDevice> physical(count);
  vkEnumeratePhysicalDevices(instance_->handle(), &count, physical.data());
  physical_ = physical.at(caps_.index);

  if (!caps_.buffer_device_address)
    throw DeviceUnsupported(caps_.name + " lacks bufferDeviceAddress (required by Vulkan 1.3)");

  policy_ = resolve_kernel_policy(caps_, environment_kernel_overrides().then(options.kernels));

  VkPhysicalDeviceVulkan13Features f13{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_3_FEATURES};
  f13.subgroupSizeControl = caps_.subgroup_size_control;
  f13.computeFullSubgroups = caps_.subgroup_size_control;
  f13.synchronization2 = VK_TRUE;
  f13.maintenance4 = VK_TRUE;
  VkPhysicalDeviceVulkan12Features f12{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_2_FEATURES, &f13};
  f12.bufferDeviceAddress = VK_TRUE;
  f12.shaderFloat16 = caps_.shader_float16;
  f12.hostQueryReset = caps_.host_query_reset;
  f12.storageBuffer8BitAccess = VK_FALSE;
  VkPhysicalDeviceVulkan11Features f11{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_1_FEATURES, &f12};
  f11.storageBuffer16BitAccess = caps_.storage_buffer_16bit;
  VkPhysicalDeviceFeatures2 feats{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_FEATURES_2, &f11};
  // Addresses are uvec2 in every kernel, so shaderInt64 is optional: where the device has
  // it, the CPU kernels' 64-bit loads may use uint64_t (policy key int64).
  feats.features.shaderInt64 = caps_.shader_int64;

  float priority = 1.0f;
  VkDeviceQueueCreateInfo queue_info{VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO};
  queue_info.queueFamilyIndex = caps_.compute_queue_family;
  queue_info.queueCount = 1;
  queue_info.pQueuePriorities = &priority;
  VkDeviceCreateInfo info{VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO, &feats};
  info.queueCreateInfoCount = 1;
  info.pQueueCreateInfos = &queue_info;
  check(vkCreateDevice(physical_, &info, nullptr, &device_), "vkCreateDevice");
  vkGetDeviceQueue(device_, caps_.compute_queue_family, 0, &queue_);
  vkGetPhysicalDeviceMemoryProperties(physical_, &memory_props_);
}

Device::~Device() {
  if (device_) {
    vkDeviceWaitIdle(device_);
    vkDestroyDevice(device_, nullptr);
  }
}

void Device::set_kernel_policy(const KernelPolicy& policy) {
  check_kernel_policy(caps_, policy);
  policy_ = policy;
}

std::string Device::fp16_unavailable() const {
  if (policy_.fp16) return "";
  if (caps_.shader_float16 && caps_.storage_buffer_16bit)
    return "f16 storage is disabled by the kernel policy (LONGSTREAM_FORCE_FP32 or --kernels f16=off)";
  return caps_.name + " lacks 16-bit storage buffers or shaderFloat16";
}

uint32_t Device::find_memory_type(uint32_t type_bits, VkMemoryPropertyFlags required,
                                  VkMemoryPropertyFlags preferred) const {
  for (int pass = 0; pass < 2; ++pass) {
    VkMemoryPropertyFlags want = pass == 0 ? (required | preferred) : required;
    for (uint32_t i = 0; i < memory_props_.memoryTypeCount; ++i)
      if ((type_bits & (1u << i)) && (memory_props_.memoryTypes[i].propertyFlags & want) == want) return i;
  }
  throw DeviceUnsupported("no suitable memory type on " + caps_.name);
}

}  // namespace longstream::vk
