#pragma once
// A logical device with one compute queue, the features the engine uses enabled, and
// the debugging kill-switches applied (LONGSTREAM_FORCE_FP32, LONGSTREAM_NO_COOPMAT).
#include <vulkan/vulkan.h>

#include <memory>
#include <string>

#include "runtime/device_info.hpp"
#include "runtime/instance.hpp"

namespace longstream::vk {

struct DeviceOptions {
  std::string selector;     // --device; falls back to $LONGSTREAM_DEVICE
  bool validation = false;  // also on with LONGSTREAM_VALIDATION=1
};

class Device {
 public:
  explicit Device(DeviceOptions options = {});
  ~Device();
  Device(const Device&) = delete;
  Device& operator=(const Device&) = delete;

  VkDevice handle() const { return device_; }
  VkPhysicalDevice physical() const { return physical_; }
  VkQueue queue() const { return queue_; }
  const DeviceCaps& caps() const { return caps_; }
  const Instance& instance() const { return *instance_; }

  // Features in use after the kill-switches.
  bool use_fp16() const { return use_fp16_; }
  // Why f16 storage cannot be used ("" when it can), for error messages.
  std::string fp16_unavailable() const;
  bool use_subgroups() const { return use_subgroups_; }
  bool is_cpu() const { return caps_.type == VK_PHYSICAL_DEVICE_TYPE_CPU; }

  uint32_t find_memory_type(uint32_t type_bits, VkMemoryPropertyFlags required,
                            VkMemoryPropertyFlags preferred = 0) const;

 private:
  std::unique_ptr<Instance> instance_;
  DeviceCaps caps_;
  VkPhysicalDevice physical_ = VK_NULL_HANDLE;
  VkDevice device_ = VK_NULL_HANDLE;
  VkQueue queue_ = VK_NULL_HANDLE;
  VkPhysicalDeviceMemoryProperties memory_props_{};
  bool use_fp16_ = false;
  bool use_subgroups_ = false;
};

}  // namespace longstream::vk
