#pragma once
// A logical device with one compute queue, the features the engine uses enabled, and
// the kernel policy (which kernel families the ops use) resolved once from its
// capabilities, the environment and the caller's overrides.
#include <vulkan/vulkan.h>

#include <memory>
#include <string>

#include "runtime/device_info.hpp"
#include "runtime/instance.hpp"
#include "runtime/kernel_policy.hpp"

namespace longstream::vk {

struct DeviceOptions {
  std::string selector;     // --device; falls back to $LONGSTREAM_DEVICE
  bool validation = false;  // also on with LONGSTREAM_VALIDATION=1
  KernelOverrides kernels;  // --kernels; applied over the environment's overrides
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
  // Another logical device on the same physical device with the same features and
  // extensions (one queue, its index 0); the caller destroys it.
  VkDevice create_sibling() const;
  const DeviceCaps& caps() const { return caps_; }
  const Instance& instance() const { return *instance_; }

  const KernelPolicy& kernel_policy() const { return policy_; }
  // Replaces the policy (tests, benchmarks); throws KernelPolicyError if the device
  // cannot run it. Graphs built afterwards use it.
  void set_kernel_policy(const KernelPolicy& policy);
  bool use_fp16() const { return policy_.fp16; }
  // Why f16 storage cannot be used ("" when it can), for error messages.
  std::string fp16_unavailable() const;
  // The one check of f16 storage a user asked for (weights, K/V caches): throws
  // DeviceUnsupported "<what>: <why not>; use <instead>" where the policy has f16 off
  // (switched off, or the device lacks 16-bit storage).
  void require_fp16(const std::string& what, const std::string& instead) const;
  // The one check of int8 storage (int8 K/V caches, int8 tensors): throws DeviceUnsupported
  // "<what>: <device> lacks storageBuffer8BitAccess (8-bit storage buffers); use <instead>".
  void require_int8(const std::string& what, const std::string& instead) const;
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
  KernelPolicy policy_;
};

// The device's kernel policy replaced by `overrides` ("gemm=tiled,norm=shared", over the
// device's defaults, ignoring the environment) until this object is destroyed: how tests
// and the perf mode run one kernel family.
class ScopedKernelPolicy {
 public:
  ScopedKernelPolicy(Device& device, const std::string& overrides)
      : device_(device), saved_(device.kernel_policy()) {
    device.set_kernel_policy(resolve_kernel_policy(device.caps(), parse_kernel_overrides(overrides)));
  }
  ~ScopedKernelPolicy() { device_.set_kernel_policy(saved_); }
  ScopedKernelPolicy(const ScopedKernelPolicy&) = delete;
  ScopedKernelPolicy& operator=(const ScopedKernelPolicy&) = delete;

 private:
  Device& device_;
  KernelPolicy saved_;
};

}  // namespace longstream::vk
