#pragma once
// What the engine needs to know about a physical device: identity, limits, features.
// Queried once; the engine's kernels and memory planning read these, never constants.
#include <vulkan/vulkan.h>

#include <cstdint>
#include <string>
#include <vector>

namespace longstream::vk {

struct MemoryHeapInfo {
  uint64_t size = 0;
  bool device_local = false;
};

// One cooperative-matrix shape the driver offers (VK_KHR_cooperative_matrix when the
// device has it, else VK_NV_cooperative_matrix): D (MxN, result) = A (MxK) x B (KxN) + C.
struct CooperativeMatrixShape {
  uint32_t m = 0, n = 0, k = 0;
  std::string a, b, c, result;  // component types: "f16", "f32", "bf16", "s8", ...
  std::string scope;            // "subgroup", "workgroup", ...
  bool saturating = false;      // KHR only
  std::string api;              // "KHR" or "NV"
  std::string describe() const;  // "16x16x16 f16*f16+f32->f32 (subgroup, KHR)"
};

// The start-up self-test of the real cooperative-matrix fragments (runtime/cooperative_matrix.hpp):
// run by a Device that enabled VK_NV_cooperative_matrix, never by query_device.
enum class FragmentSelfTestState { NotRun, Passed, Failed };

struct DeviceCaps {
  uint32_t index = 0;
  std::string name;
  VkPhysicalDeviceType type = VK_PHYSICAL_DEVICE_TYPE_OTHER;
  uint32_t vendor_id = 0, device_id = 0;
  std::string driver_name, driver_info;
  VkDriverId driver_id{};
  uint32_t api_version = 0;

  uint64_t max_storage_buffer_range = 0;
  uint64_t max_memory_allocation_size = 0;
  uint64_t max_buffer_size = 0;
  uint32_t max_shared_memory = 0;
  uint32_t max_workgroup_size[3] = {0, 0, 0};
  uint32_t max_workgroup_invocations = 0;
  uint32_t max_workgroup_count[3] = {0, 0, 0};
  uint32_t max_push_constants = 0;

  uint32_t subgroup_size = 0, min_subgroup_size = 0, max_subgroup_size = 0;
  VkSubgroupFeatureFlags subgroup_ops = 0;
  bool subgroup_in_compute = false;
  bool subgroup_size_control = false;

  bool buffer_device_address = false;
  bool shader_float16 = false;
  bool storage_buffer_16bit = false;
  bool shader_int64 = false;
  bool host_query_reset = false;
  bool nv_cooperative_matrix = false;   // VK_NV_cooperative_matrix and its cooperativeMatrix feature (GL_NV_cooperative_matrix)
  bool vulkan_memory_model = false;     // vulkanMemoryModel: cooperative-matrix modules declare it
  bool khr_cooperative_matrix = false;  // reported only; Debian 12 glslang cannot compile it
  std::vector<CooperativeMatrixShape> cooperative_matrix_shapes;  // NV shapes are used (runtime/cooperative_matrix.hpp)
  // Set by a Device that enabled VK_NV_cooperative_matrix, its feature and vulkanMemoryModel
  // (where the real fragments may be used): modules declaring them may then be built.
  bool cooperative_matrix_enabled = false;
  FragmentSelfTestState cooperative_matrix_self_test = FragmentSelfTestState::NotRun;
  std::string cooperative_matrix_self_test_detail;  // one line, when it ran
  float timestamp_period_ns = 0;
  uint32_t timestamp_valid_bits = 0;
  uint32_t compute_queue_family = UINT32_MAX;

  std::vector<MemoryHeapInfo> heaps;

  uint64_t device_local_bytes() const;
  std::string type_name() const;  // "discrete GPU", "integrated GPU", "virtual GPU", "CPU", "other"
  std::string type_word() const;  // "discrete", "integrated", "virtual", "cpu", "other"
  // Multi-line human-readable description (for `longstream devices`).
  std::string describe() const;
};

// One physical device's capabilities (`index`: its place in the instance's enumeration);
// runtime/device_catalog.hpp lists them all.
DeviceCaps query_device(VkInstance instance, VkPhysicalDevice physical, uint32_t index);

}  // namespace longstream::vk
