#include "runtime/device.hpp"

#include <utility>
#include <vector>

#include "runtime/cooperative_matrix.hpp"
#include "runtime/device_catalog.hpp"
#include "runtime/fragment_self_test.hpp"
#include "runtime/fragment_timing.hpp"
#include "runtime/load_timing.hpp"
#include "runtime/vk_error.hpp"
#include "runtime/vulkan_khr_cooperative_matrix.hpp"

namespace longstream::vk {

namespace {

// The logical device with the features the engine uses: made once per Device, and again
// for each of the pipeline library's warm-up devices (runtime/jit_warmup.hpp), whose
// shaders must compile exactly as the device's own.
VkDevice create_logical_device(VkPhysicalDevice physical, const DeviceCaps& caps, bool try_nv, bool try_khr) {
  const bool try_fragments = try_nv || try_khr;
  VkPhysicalDeviceCooperativeMatrixFeaturesNV nv_fragments{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_COOPERATIVE_MATRIX_FEATURES_NV};
  nv_fragments.cooperativeMatrix = VK_TRUE;
  khr::CooperativeMatrixFeatures khr_fragments;
  khr_fragments.cooperativeMatrix = VK_TRUE;
  std::vector<const char*> extensions;
  void* fragment_features = nullptr;
  if (try_nv) {
    extensions.push_back("VK_NV_cooperative_matrix");
    fragment_features = &nv_fragments;
  }
  if (try_khr) {
    extensions.push_back(khr::kCooperativeMatrixExtension);
    khr_fragments.pNext = fragment_features;
    fragment_features = &khr_fragments;
  }
  VkPhysicalDeviceVulkan13Features f13{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_3_FEATURES, fragment_features};
  f13.subgroupSizeControl = caps.subgroup_size_control;
  f13.computeFullSubgroups = caps.subgroup_size_control;
  f13.synchronization2 = VK_TRUE;
  f13.maintenance4 = VK_TRUE;
  VkPhysicalDeviceVulkan12Features f12{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_2_FEATURES, &f13};
  f12.bufferDeviceAddress = VK_TRUE;
  f12.shaderFloat16 = caps.shader_float16;
  f12.hostQueryReset = caps.host_query_reset;
  f12.storageBuffer8BitAccess = caps.storage_buffer_8bit;
  f12.vulkanMemoryModel = try_fragments;
  VkPhysicalDeviceVulkan11Features f11{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_1_FEATURES, &f12};
  f11.storageBuffer16BitAccess = caps.storage_buffer_16bit;
  VkPhysicalDeviceFeatures2 feats{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_FEATURES_2, &f11};
  // Addresses are uvec2 in every kernel, so shaderInt64 is optional: where the device has
  // it, the CPU kernels' 64-bit loads may use uint64_t (policy key int64).
  feats.features.shaderInt64 = caps.shader_int64;

  float priority = 1.0f;
  VkDeviceQueueCreateInfo queue_info{VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO};
  queue_info.queueFamilyIndex = caps.compute_queue_family;
  queue_info.queueCount = 1;
  queue_info.pQueuePriorities = &priority;
  VkDeviceCreateInfo info{VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO, &feats};
  info.queueCreateInfoCount = 1;
  info.pQueueCreateInfos = &queue_info;
  info.enabledExtensionCount = static_cast<uint32_t>(extensions.size());
  info.ppEnabledExtensionNames = extensions.empty() ? nullptr : extensions.data();
  VkDevice device = VK_NULL_HANDLE;
  check(vkCreateDevice(physical, &info, nullptr, &device), "vkCreateDevice");
  return device;
}

}  // namespace

Device::Device(DeviceOptions options) {
  instance_ = std::make_unique<Instance>(InstanceOptions{options.validation});
  const DeviceCatalog catalog(*instance_);
  caps_ = catalog.select(options.selector);
  physical_ = catalog.physical(caps_);

  if (!caps_.buffer_device_address)
    throw DeviceUnsupported(caps_.name + " lacks bufferDeviceAddress (required by Vulkan 1.3)");

  const KernelOverrides overrides = environment_kernel_overrides().then(options.kernels);
  // The real cooperative-matrix fragments of each extension: the extension, its feature and
  // the Vulkan memory model their modules declare are enabled only where the policy may use
  // them (both where the device has both and the overrides name neither), and then checked
  // by the self-test below.
  const bool try_nv = real_fragments_wanted(caps_, overrides, FragmentApi::Nv);
  const bool try_khr = real_fragments_wanted(caps_, overrides, FragmentApi::Khr);

  device_ = create_logical_device(physical_, caps_, try_nv, try_khr);
  vkGetDeviceQueue(device_, caps_.compute_queue_family, 0, &queue_);
  vkGetPhysicalDeviceMemoryProperties(physical_, &memory_props_);

  try {
    for (const auto& [api, wanted] : {std::pair{FragmentApi::Nv, try_nv}, std::pair{FragmentApi::Khr, try_khr}}) {
      if (!wanted) continue;
      caps_.fragments(api).enabled = true;
      FragmentApiState state = self_test_fragments(*this, api);
      state.enabled = true;
      if (state.self_test == FragmentSelfTestState::Passed) {
        // Fragments without the hardware behind them: used only where faster than the tiled GEMM.
        const FragmentTiming timing = time_fragments_against_tiled(*this, api, state.passed);
        state.faster_than_tiled = timing.faster;
        state.timing_detail = timing.detail;
      }
      caps_.fragments(api) = std::move(state);
    }
    // The CPU GEMM's loads: timed unless the overrides name the GEMM.
    if (caps_.type == VK_PHYSICAL_DEVICE_TYPE_CPU && !overrides.get(&KernelPolicy::gemm)) {
      const LoadTiming timing = time_texel_against_address_loads(*this, caps_.shader_int64);
      caps_.texel_loads_timed = timing.timed;
      caps_.texel_loads_faster = timing.texel_faster;
      caps_.load_timing_detail = timing.detail;
    }
    policy_ = resolve_kernel_policy(caps_, overrides);
  } catch (...) {
    vkDestroyDevice(device_, nullptr);  // the destructor does not run for a throwing constructor
    throw;
  }
}

Device::~Device() {
  if (device_) {
    vkDeviceWaitIdle(device_);
    vkDestroyDevice(device_, nullptr);
  }
}

VkDevice Device::create_sibling() const {
  return create_logical_device(physical_, caps_, caps_.fragments(FragmentApi::Nv).enabled,
                               caps_.fragments(FragmentApi::Khr).enabled);
}

void Device::set_kernel_policy(const KernelPolicy& policy) { policy_ = check_kernel_policy(caps_, policy); }

std::string Device::fp16_unavailable() const {
  if (policy_.fp16) return "";
  if (caps_.shader_float16 && caps_.storage_buffer_16bit)
    return "f16 storage is disabled by the kernel policy (LONGSTREAM_FORCE_FP32 or --kernels f16=off)";
  return caps_.name + " lacks 16-bit storage buffers or shaderFloat16";
}

void Device::require_fp16(const std::string& what, const std::string& instead) const {
  if (!use_fp16()) throw DeviceUnsupported(what + ": " + fp16_unavailable() + "; use " + instead);
}

void Device::require_int8(const std::string& what, const std::string& instead) const {
  if (!caps_.storage_buffer_8bit)
    throw DeviceUnsupported(what + ": " + caps_.name + " lacks storageBuffer8BitAccess (8-bit storage buffers); use " +
                            instead);
}

uint32_t Device::find_memory_type(uint32_t type_bits, VkMemoryPropertyFlags required,
                                  VkMemoryPropertyFlags preferred) const {
  for (int pass = 0; pass < 2; ++pass) {
    VkMemoryPropertyFlags want = pass == 0 ? (required | preferred) : required;
    for (uint32_t i = 0; i < memory_props_.memoryTypeCount; ++i)
      if ((type_bits & (1u << i)) && (memory_props_.memoryTypes[i].propertyFlags & want) == want) return i;
  }
  throw DeviceUnsupported("no suitable memory type on " + caps_.name);
}

}  // namespace longstream::vk
