#pragma once
// Opening a Vulkan device: which one, validation, kernel policy.
//
//   longstream::Device device = longstream::Device::open();          // the best device
//   longstream::Device cpu = longstream::Device::open({.device = "llvmpipe"});
//
// Ownership: Device is a cheap handle to shared state; copies refer to the same device,
// and every Model and Session made from it keeps it alive.
// Threading: a Device and everything made from it (models, sessions) must be used from one
// thread at a time. Different Devices are independent.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "longstream/error.hpp"

namespace longstream {

struct DeviceOptions {
  // Index (as list_devices() numbers them) or a case-insensitive substring of the name;
  // empty: LONGSTREAM_DEVICE if set, else discrete > integrated > virtual > CPU.
  std::string device;
  bool validation = false;  // Khronos validation layer; messages go to stderr
  // The CLI's --kernels value, "key=value,..." (docs/performance.md); empty: defaults.
  std::string kernels;
};

struct DeviceInfo {
  int index = 0;
  std::string name;
  std::string type;          // "discrete", "integrated", "virtual", "cpu", "other"
  std::string driver;        // driver name and version
  uint64_t memory_bytes = 0; // largest device-local heap
  bool f16 = false;          // 16-bit storage and f16 arithmetic (f16 weights and caches)
  bool cooperative_matrix = false;
};

class LONGSTREAM_API Device {
 public:
  // Throws DeviceError when no Vulkan device matches or the device cannot be created.
  static Device open(const DeviceOptions& options = {});

  DeviceInfo info() const;
  // The kernel policy in effect, as `longstream devices` prints it ("gemm=regblock attention=lanes ...").
  std::string kernel_policy() const;

  struct State;  // internal
  explicit Device(std::shared_ptr<State> state);
  const std::shared_ptr<State>& state() const { return state_; }

 private:
  std::shared_ptr<State> state_;
};

// Every Vulkan device the loader reports; empty (not an error) when there is none.
LONGSTREAM_API std::vector<DeviceInfo> list_devices();

}  // namespace longstream
