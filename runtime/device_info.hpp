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

// One fragment multiply-accumulate: D (m x n, f32) += A (m x k, f16) * B (k x n, f16).
struct FragmentShape {
  uint32_t m = 16, n = 16, k = 16;
  bool operator==(const FragmentShape&) const = default;
};

// The two extensions that give real fragments (shaders/include/coopmat_fragments.glsl).
enum class FragmentApi { Nv, Khr };
const char* fragment_api_name(FragmentApi api);  // "NV", "KHR"

// The start-up self-test of the real cooperative-matrix fragments (runtime/cooperative_matrix.hpp):
// run by a Device that enabled the extension, never by query_device.
enum class FragmentSelfTestState { NotRun, Passed, Failed };

// One extension's real fragments on a device, as a Device found them.
struct FragmentApiState {
  // The Device enabled the extension, its cooperativeMatrix feature and vulkanMemoryModel
  // (where the policy may use them): modules declaring them may then be built.
  bool enabled = false;
  // Passed: at least one usable shape passed (those are `passed`); Failed: none did.
  FragmentSelfTestState self_test = FragmentSelfTestState::NotRun;
  std::string self_test_detail;       // one clause per shape tested, "; "-joined
  std::vector<FragmentShape> passed;  // the usable shapes whose self-test passed, in driver order
  // Whether a fragment GEMM beat the tiled kernel in the start-up timing (drivers exist
  // that advertise fragments without the hardware); only where the self-test passed.
  bool faster_than_tiled = true;
  std::string timing_detail;  // one line, when it was timed
};

struct DeviceCaps {
  uint32_t index = 0;
  std::string name;
  VkPhysicalDeviceType type = VK_PHYSICAL_DEVICE_TYPE_OTHER;
  uint32_t vendor_id = 0, device_id = 0;
  std::string driver_name, driver_info;
  VkDriverId driver_id{};
  uint32_t api_version = 0;

  uint64_t max_storage_buffer_range = 0;
  // Texel buffers (the CPU GEMM's texel-fetch loads, linear_regblock's texel variant).
  uint64_t max_texel_buffer_elements = 0;
  uint64_t min_texel_buffer_offset_alignment = 0;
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
  bool storage_buffer_8bit = false;  // storageBuffer8BitAccess: what int8 weights and K/V caches need
  bool shader_int64 = false;
  bool host_query_reset = false;
  bool nv_cooperative_matrix = false;   // VK_NV_cooperative_matrix and its cooperativeMatrix feature (GL_NV_cooperative_matrix)
  bool khr_cooperative_matrix = false;  // VK_KHR_cooperative_matrix and its cooperativeMatrix feature (GL_KHR_cooperative_matrix)
  bool vulkan_memory_model = false;     // vulkanMemoryModel: cooperative-matrix modules declare it
  std::vector<CooperativeMatrixShape> cooperative_matrix_shapes;  // KHR ones, then NV ones (runtime/cooperative_matrix.hpp)
  FragmentApiState nv_fragments, khr_fragments;  // set by a Device
  bool offers(FragmentApi api) const { return api == FragmentApi::Nv ? nv_cooperative_matrix : khr_cooperative_matrix; }
  const FragmentApiState& fragments(FragmentApi api) const { return api == FragmentApi::Nv ? nv_fragments : khr_fragments; }
  FragmentApiState& fragments(FragmentApi api) { return api == FragmentApi::Nv ? nv_fragments : khr_fragments; }
  // A CPU Device's timing of texel fetches against address loads (runtime/load_timing.hpp):
  // the default CPU GEMM reads through texels where they were faster.
  bool texel_loads_timed = false, texel_loads_faster = false;
  std::string load_timing_detail;  // one line, once timed (or why not)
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
