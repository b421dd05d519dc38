// longstream::Device (longstream/device.hpp) over vk::Context: device choice, validation
// and the kernel policy as `longstream run --device --validation --kernels` make them.
#include <algorithm>

#include "engine/api/api_state.hpp"
#include "runtime/device_catalog.hpp"
#include "runtime/kernel_policy.hpp"

namespace longstream {
namespace {

DeviceInfo info_of(const vk::DeviceCaps& caps) {
  DeviceInfo info;
  info.index = int(caps.index);
  info.name = caps.name;
  info.type = caps.type_word();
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
  info.cooperative_matrix = device.kernel_policy().real_coopmat();
  return info;
}

std::string Device::kernel_policy() const { return state_->ctx.device().kernel_policy().describe(); }

// As `longstream devices` lists them: devices that could use real cooperative-matrix
// fragments are created to self-test them, so `cooperative_matrix` is the default policy's.
std::vector<DeviceInfo> list_devices() {
  try {
    std::vector<DeviceInfo> out;
    for (const auto& caps : vk::list_devices(vk::SelfTest::Run)) {
      const vk::KernelPolicy policy = vk::resolve_kernel_policy(caps);
      DeviceInfo info = info_of(caps);
      info.f16 = policy.fp16;
      info.cooperative_matrix = policy.real_coopmat();
      out.push_back(std::move(info));
    }
    return out;
  } catch (...) {
    api::rethrow_translated("devices");
  }
}

}  // namespace longstream
