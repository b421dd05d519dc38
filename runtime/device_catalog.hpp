#pragma once
// The one list of Vulkan devices and the one way to choose among them, used by vk::Device,
// `longstream devices` (and every --device), and the public API's list_devices.
#include <vulkan/vulkan.h>

#include <string>
#include <vector>

#include "runtime/device_info.hpp"
#include "runtime/instance.hpp"

namespace longstream::vk {

// Run: a listing creates each device that could use real cooperative-matrix fragments, so
// that its capabilities carry the start-up self-test result (and its kernel policy the
// choice a created device makes). Devices without such fragments are never created.
enum class SelfTest { Skip, Run };

class DeviceCatalog {
 public:
  // Enumerates `instance`'s devices once.
  explicit DeviceCatalog(const Instance& instance, SelfTest self_test = SelfTest::Skip);

  const std::vector<DeviceCaps>& devices() const { return devices_; }
  VkPhysicalDevice physical(const DeviceCaps& device) const { return physical_.at(device.index); }
  // select_device over this catalog.
  const DeviceCaps& select(const std::string& selector) const { return select_device(devices_, selector); }

  // `selector` (--device) is an index or a case-insensitive name substring; empty means
  // $LONGSTREAM_DEVICE, and without it discrete > integrated > virtual > CPU. Throws
  // DeviceUnsupported naming the available devices if nothing matches.
  static const DeviceCaps& select_device(const std::vector<DeviceCaps>& devices, const std::string& selector);

 private:
  std::vector<VkPhysicalDevice> physical_;
  std::vector<DeviceCaps> devices_;
};

// Every device, on an instance of its own: empty (not an error) where no Vulkan driver is
// installed.
std::vector<DeviceCaps> list_devices(SelfTest self_test);

// select_device without the environment: the selector as given, or the best type.
const DeviceCaps& choose_device(const std::vector<DeviceCaps>& devices, const std::string& selector);

}  // namespace longstream::vk
