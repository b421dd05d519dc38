#include "runtime/device_catalog.hpp"

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <memory>

#include "runtime/cooperative_matrix.hpp"
#include "runtime/device.hpp"
#include "runtime/vk_error.hpp"

namespace longstream::vk {
namespace {

int type_rank(VkPhysicalDeviceType t) {
  switch (t) {
    case VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU: return 4;
    case VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU: return 3;
    case VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU: return 2;
    case VK_PHYSICAL_DEVICE_TYPE_CPU: return 1;
    default: return 0;
  }
}

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

// The real fragments are self-tested when a device is created with them enabled, and a CPU
// device times its GEMM's loads (runtime/load_timing.hpp): create the device where either
// applies, so that its report and kernel choices include the result.
DeviceCaps with_fragment_self_test(const DeviceCaps& d) {
  if (usable_fragment_shapes(d, FragmentApi::Nv).empty() && usable_fragment_shapes(d, FragmentApi::Khr).empty() &&
      d.type != VK_PHYSICAL_DEVICE_TYPE_CPU)
    return d;
  try {
    DeviceOptions options;
    options.selector = std::to_string(d.index);
    Device device(options);
    return device.caps();
  } catch (const std::exception& e) {
    DeviceCaps c = d;
    for (FragmentApi api : {FragmentApi::Nv, FragmentApi::Khr})
      if (c.offers(api)) c.fragments(api).self_test_detail = std::string("could not create the device: ") + e.what();
    if (c.type == VK_PHYSICAL_DEVICE_TYPE_CPU) c.load_timing_detail = std::string("could not create the device: ") + e.what();
    return c;
  }
}

}  // namespace

DeviceCatalog::DeviceCatalog(const Instance& instance, SelfTest self_test) {
  uint32_t count = 0;
  check(vkEnumeratePhysicalDevices(instance.handle(), &count, nullptr), "vkEnumeratePhysicalDevices");
  physical_.resize(count);
  check(vkEnumeratePhysicalDevices(instance.handle(), &count, physical_.data()), "vkEnumeratePhysicalDevices");
  physical_.resize(count);
  for (uint32_t i = 0; i < count; ++i) {
    DeviceCaps caps = query_device(instance.handle(), physical_[i], i);
    devices_.push_back(self_test == SelfTest::Run ? with_fragment_self_test(caps) : std::move(caps));
  }
}

const DeviceCaps& DeviceCatalog::select_device(const std::vector<DeviceCaps>& devices, const std::string& selector) {
  if (!selector.empty()) return choose_device(devices, selector);
  const char* env = std::getenv("LONGSTREAM_DEVICE");
  return choose_device(devices, env ? env : "");
}

std::vector<DeviceCaps> list_devices(SelfTest self_test) {
  std::unique_ptr<Instance> instance;
  try {
    instance = std::make_unique<Instance>();
  } catch (const VulkanError& e) {
    // No Vulkan driver at all: no devices, not an error.
    if (e.result() == VK_ERROR_INCOMPATIBLE_DRIVER || e.result() == VK_ERROR_INITIALIZATION_FAILED) return {};
    throw;
  }
  return DeviceCatalog(*instance, self_test).devices();
}

const DeviceCaps& choose_device(const std::vector<DeviceCaps>& devices, const std::string& selector) {
  auto list = [&] {
    std::string s;
    for (const auto& d : devices) s += (s.empty() ? "" : ", ") + std::to_string(d.index) + ": " + d.name;
    return s.empty() ? std::string("none") : s;
  };
  std::vector<const DeviceCaps*> usable;
  for (const auto& d : devices)
    if (d.compute_queue_family != UINT32_MAX) usable.push_back(&d);
  if (usable.empty()) throw DeviceUnsupported("no Vulkan device with a compute queue (devices: " + list() + ")");
  if (!selector.empty()) {
    bool numeric = std::all_of(selector.begin(), selector.end(), [](char ch) { return std::isdigit(static_cast<unsigned char>(ch)); });
    for (const auto* d : usable) {
      if (numeric ? std::to_string(d->index) == selector : lower(d->name).find(lower(selector)) != std::string::npos)
        return *d;
    }
    throw DeviceUnsupported("no Vulkan device matches '" + selector + "' (devices: " + list() + ")");
  }
  const DeviceCaps* best = usable.front();
  for (const auto* d : usable)
    if (type_rank(d->type) > type_rank(best->type)) best = d;
  return *best;
}

}  // namespace longstream::vk
