// longstream::Device (longstream/device.hpp) over vk::Context: device choice, validation
// and the kernel policy as `longstream run --device --validation --kernels` make them.
#include <algorithm>

#include "engine/api/api_state.hpp"
#include "runtime/cooperative_matrix.hpp"
#include "runtime/instance.hpp"
#include "runtime/kernel_policy.hpp"
#include "runtime/vk_error.hpp"

namespace longstream {
namespace {

const char* type_word(VkPhysicalDeviceType type) {
  switch (type) {
    case VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU: return "discrete";
    case VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU: return "integrated";
    case VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU: return "virtual";
    case VK_PHYSICAL_DEVICE_TYPE_CPU: return "cpu";
    default: return "other";
  }
}

DeviceInfo info_of(const vk::DeviceCaps& caps) {
  DeviceInfo info;
  info.index = int(caps.index);
  info.name = caps.name;
  info.type = type_word(caps.type);
  info.driver = caps.driver_name + (caps.driver_info.empty() ? "" : " " + caps.driver_info);
  for (const auto& heap : caps.heaps)
    if (heap.device_local) info.memory_bytes = std::max(info.memory_bytes, heap.size);
  return info;
}

}  // namespace

Device::Device(std::shared_ptr<State> state) : state_(std::move(state)) {
  if (!state_) throw InvalidArgument("device: no device state");
}

Device Device::open(const DeviceOptions& options) {
  vk::DeviceOptions o;
  o.selector = options.device;
  o.validation = options.validation;
  try {
    o.kernels = vk::parse_kernel_overrides(options.kernels, "kernels");
  } catch (const vk::KernelPolicyError& e) {
    throw InvalidArgument(std::string("device: ") + e.what());
  }
  try {
    return Device(std::make_shared<State>(std::move(o)));
  } catch (...) {
    api::rethrow_translated("device");
  }
}

// The opened device: f16 and cooperative matrices as its kernel policy allows them.
DeviceInfo Device::info() const {
  const vk::Device& device = state_->ctx.device();
  DeviceInfo info = info_of(device.caps());
  info.f16 = device.use_fp16();
  info.cooperative_matrix = device.kernel_policy().cooperative_matrix;
  return info;
}

std::string Device::kernel_policy() const { return state_->ctx.device().kernel_policy().describe(); }

// Capabilities only: no device is created (the cooperative-matrix self-test has not run).
std::vector<DeviceInfo> list_devices() {
  try {
    std::unique_ptr<vk::Instance> instance;
    try {
      instance = std::make_unique<vk::Instance>();
    } catch (const vk::VulkanError& e) {
      // No Vulkan driver at all: no devices, not an error.
      if (e.result() == VK_ERROR_INCOMPATIBLE_DRIVER || e.result() == VK_ERROR_INITIALIZATION_FAILED) return {};
      throw;
    }
    std::vector<DeviceInfo> out;
    for (const auto& caps : vk::query_devices(instance->handle())) {
      DeviceInfo info = info_of(caps);
      info.f16 = vk::resolve_kernel_policy(caps).fp16;
      info.cooperative_matrix = caps.nv_cooperative_matrix && vk::usable_fragment_shape(caps).has_value();
      out.push_back(std::move(info));
    }
    return out;
  } catch (...) {
    api::rethrow_translated("devices");
  }
}

}  // namespace longstream
