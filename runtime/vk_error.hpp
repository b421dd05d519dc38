#pragma once
// Vulkan failures become exceptions naming the operation and the VkResult.
#include <vulkan/vulkan.h>

#include <stdexcept>
#include <string>

namespace longstream::vk {

class VulkanError : public std::runtime_error {
 public:
  VulkanError(const std::string& what, VkResult result);
  VkResult result() const { return result_; }

 private:
  VkResult result_;
};

// Thrown when the device lacks something the engine needs (a feature, a limit, memory).
class DeviceUnsupported : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

const char* result_name(VkResult result);

inline void check(VkResult result, const char* operation) {
  if (result != VK_SUCCESS) throw VulkanError(operation, result);
}

}  // namespace longstream::vk
