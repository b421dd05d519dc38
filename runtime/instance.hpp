#pragma once
// Vulkan instance with the optional Khronos validation layer. Validation is on when
// LONGSTREAM_VALIDATION=1 (always in tests); every validation message is printed on
// stderr and counted, so a test can fail on any of them.
#include <vulkan/vulkan.h>

#include <atomic>
#include <string>

namespace longstream::vk {

struct InstanceOptions {
  bool validation = false;  // also forced on by LONGSTREAM_VALIDATION=1
};

class Instance {
 public:
  explicit Instance(InstanceOptions options = {});
  ~Instance();
  Instance(const Instance&) = delete;
  Instance& operator=(const Instance&) = delete;

  VkInstance handle() const { return instance_; }
  bool validation_enabled() const { return validation_; }

 private:
  VkInstance instance_ = VK_NULL_HANDLE;
  VkDebugUtilsMessengerEXT messenger_ = VK_NULL_HANDLE;
  bool validation_ = false;
};

// Number of validation warnings and errors reported since the process started.
uint64_t validation_message_count();
bool env_flag(const char* name);  // "1", "true", "yes", "on"

}  // namespace longstream::vk
