#include "runtime/device_info.hpp"

#include <cstring>
#include <sstream>

#include "runtime/vulkan_khr_cooperative_matrix.hpp"

namespace longstream::vk {
namespace {

struct TypeNames {
  VkPhysicalDeviceType type;
  const char* word;  // type_word()
  const char* name;  // type_name()
};
constexpr TypeNames kTypes[] = {{VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU, "discrete", "discrete GPU"},
                                {VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU, "integrated", "integrated GPU"},
                                {VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU, "virtual", "virtual GPU"},
                                {VK_PHYSICAL_DEVICE_TYPE_CPU, "cpu", "CPU"}};

std::string mib(uint64_t bytes) {
  std::ostringstream o;
  o << bytes / (1024 * 1024) << " MiB";
  return o.str();
}

std::string component_name(uint32_t t) {  // VkComponentTypeKHR (the NV values are the same)
  switch (t) {
    case 0: return "f16";
    case 1: return "f32";
    case 2: return "f64";
    case 3: return "s8";
    case 4: return "s16";
    case 5: return "s32";
    case 6: return "s64";
    case 7: return "u8";
    case 8: return "u16";
    case 9: return "u32";
    case 10: return "u64";
    case 1000141000: return "bf16";
    case 1000491000: return "s8-packed";
    case 1000491001: return "u8-packed";
    case 1000491002: return "e4m3";
    case 1000491003: return "e5m2";
    default: return "type" + std::to_string(t);
  }
}

std::string scope_name(uint32_t s) {  // VkScopeKHR / VkScopeNV
  switch (s) {
    case 1: return "device";
    case 2: return "workgroup";
    case 3: return "subgroup";
    case 5: return "queue family";
    default: return "scope" + std::to_string(s);
  }
}

// The shapes the driver lists, KHR ones then NV ones; empty when it lists none or the
// query is unavailable.
std::vector<CooperativeMatrixShape> cooperative_matrix_shapes(VkInstance instance, VkPhysicalDevice pd, bool khr, bool nv) {
  std::vector<CooperativeMatrixShape> out;
  if (khr) {
    auto get = reinterpret_cast<khr::GetCooperativeMatrixProperties>(
        vkGetInstanceProcAddr(instance, khr::kGetCooperativeMatrixProperties));
    uint32_t n = 0;
    if (get && get(pd, &n, nullptr) == VK_SUCCESS && n > 0) {
      std::vector<khr::CooperativeMatrixProperties> props(n);
      if (const VkResult r = get(pd, &n, props.data()); r == VK_SUCCESS || r == VK_INCOMPLETE) {
        props.resize(n);
        for (const auto& p : props)
          out.push_back({p.MSize, p.NSize, p.KSize, component_name(p.AType), component_name(p.BType), component_name(p.CType),
                         component_name(p.ResultType), scope_name(p.scope), p.saturatingAccumulation != VK_FALSE, "KHR"});
      }
    }
  }
  if (nv) {
    auto get = reinterpret_cast<PFN_vkGetPhysicalDeviceCooperativeMatrixPropertiesNV>(
        vkGetInstanceProcAddr(instance, "vkGetPhysicalDeviceCooperativeMatrixPropertiesNV"));
    uint32_t n = 0;
    if (get && get(pd, &n, nullptr) == VK_SUCCESS && n > 0) {
      std::vector<VkCooperativeMatrixPropertiesNV> props(n, VkCooperativeMatrixPropertiesNV{VK_STRUCTURE_TYPE_COOPERATIVE_MATRIX_PROPERTIES_NV});
      if (const VkResult r = get(pd, &n, props.data()); r == VK_SUCCESS || r == VK_INCOMPLETE) {
        props.resize(n);
        for (const auto& p : props)
          out.push_back({p.MSize, p.NSize, p.KSize, component_name(p.AType), component_name(p.BType), component_name(p.CType),
                         component_name(p.DType), scope_name(p.scope), false, "NV"});
      }
    }
  }
  return out;
}

// "    cooperative-matrix self-test (NV): passed (...)\n", nothing where it was not run.
std::string describe_fragments(FragmentApi api, const FragmentApiState& f) {
  if (f.self_test == FragmentSelfTestState::NotRun && f.self_test_detail.empty()) return "";
  std::string s = std::string("    cooperative-matrix self-test (") + fragment_api_name(api) + "): ";
  switch (f.self_test) {
    case FragmentSelfTestState::NotRun: s += "not run"; break;
    case FragmentSelfTestState::Passed: s += "passed"; break;
    case FragmentSelfTestState::Failed: s += "FAILED"; break;
  }
  s += (f.self_test_detail.empty() ? "" : " (" + f.self_test_detail + ")") + "\n";
  if (!f.timing_detail.empty())
    s += std::string("    fragment GEMM vs tiled (") + fragment_api_name(api) + "): " + f.timing_detail +
         (f.faster_than_tiled ? "" : "; the fragments are not used") + "\n";
  return s;
}

}  // namespace

const char* fragment_api_name(FragmentApi api) { return api == FragmentApi::Nv ? "NV" : "KHR"; }

std::string CooperativeMatrixShape::describe() const {
  return std::to_string(m) + "x" + std::to_string(n) + "x" + std::to_string(k) + " " + a + "*" + b + "+" + c + "->" + result +
         " (" + scope + (saturating ? ", saturating" : "") + ", " + api + ")";
}

uint64_t DeviceCaps::device_local_bytes() const {
  uint64_t total = 0;
  for (const auto& h : heaps)
    if (h.device_local) total += h.size;
  return total;
}

std::string DeviceCaps::type_name() const {
  for (const auto& t : kTypes)
    if (t.type == type) return t.name;
  return "other";
}

std::string DeviceCaps::type_word() const {
  for (const auto& t : kTypes)
    if (t.type == type) return t.word;
  return "other";
}

std::string DeviceCaps::describe() const {
  std::ostringstream o;
  o << "[" << index << "] " << name << " (" << type_name() << ")\n"
    << "    driver: " << driver_name << " " << driver_info << ", Vulkan " << VK_API_VERSION_MAJOR(api_version)
    << "." << VK_API_VERSION_MINOR(api_version) << "." << VK_API_VERSION_PATCH(api_version) << "\n";
  for (size_t i = 0; i < heaps.size(); ++i)
    o << "    memory heap " << i << ": " << mib(heaps[i].size) << (heaps[i].device_local ? " device-local" : "") << "\n";
  o << "    maxStorageBufferRange: " << max_storage_buffer_range << " (" << mib(max_storage_buffer_range) << ")\n"
    << "    maxMemoryAllocationSize: " << max_memory_allocation_size << " (" << mib(max_memory_allocation_size) << ")\n"
    << "    maxBufferSize: " << max_buffer_size << "\n"
    << "    maxTexelBufferElements: " << max_texel_buffer_elements << ", minTexelBufferOffsetAlignment: "
    << min_texel_buffer_offset_alignment << "\n"
    << "    maxComputeSharedMemorySize: " << max_shared_memory << "\n"
    << "    maxComputeWorkGroupSize: " << max_workgroup_size[0] << " x " << max_workgroup_size[1] << " x "
    << max_workgroup_size[2] << ", invocations " << max_workgroup_invocations << "\n"
    << "    maxComputeWorkGroupCount: " << max_workgroup_count[0] << " x " << max_workgroup_count[1] << " x "
    << max_workgroup_count[2] << "\n"
    << "    maxPushConstantsSize: " << max_push_constants << "\n"
    << "    subgroup size: " << subgroup_size << " (min " << min_subgroup_size << ", max " << max_subgroup_size
    << ", size control " << (subgroup_size_control ? "yes" : "no") << "), compute: "
    << (subgroup_in_compute ? "yes" : "no") << ", ops:";
  const std::pair<VkSubgroupFeatureFlagBits, const char*> ops[] = {
      {VK_SUBGROUP_FEATURE_BASIC_BIT, "basic"}, {VK_SUBGROUP_FEATURE_VOTE_BIT, "vote"},
      {VK_SUBGROUP_FEATURE_ARITHMETIC_BIT, "arithmetic"}, {VK_SUBGROUP_FEATURE_BALLOT_BIT, "ballot"},
      {VK_SUBGROUP_FEATURE_SHUFFLE_BIT, "shuffle"}, {VK_SUBGROUP_FEATURE_SHUFFLE_RELATIVE_BIT, "shuffle-relative"},
      {VK_SUBGROUP_FEATURE_CLUSTERED_BIT, "clustered"}, {VK_SUBGROUP_FEATURE_QUAD_BIT, "quad"}};
  for (const auto& [bit, label] : ops)
    if (subgroup_ops & bit) o << " " << label;
  o << "\n    shaderFloat16: " << (shader_float16 ? "yes" : "no")
    << ", 16-bit storage: " << (storage_buffer_16bit ? "yes" : "no")
    << ", 8-bit storage: " << (storage_buffer_8bit ? "yes" : "no")
    << ", shaderInt64: " << (shader_int64 ? "yes" : "no")
    << ", bufferDeviceAddress: " << (buffer_device_address ? "yes" : "no") << "\n"
    << "    cooperative matrix: NV " << (nv_cooperative_matrix ? "yes" : "no") << ", KHR "
    << (khr_cooperative_matrix ? "yes" : "no") << "\n";
  if (!cooperative_matrix_shapes.empty()) {
    o << "    cooperative matrix shapes (MxNxK A*B+C->D):";
    for (const auto& shape : cooperative_matrix_shapes) o << "\n      " << shape.describe();
    o << "\n";
  }
  o << describe_fragments(FragmentApi::Khr, khr_fragments) << describe_fragments(FragmentApi::Nv, nv_fragments);
  if (!load_timing_detail.empty())
    o << "    CPU GEMM loads: " << load_timing_detail
      << (texel_loads_faster ? "; texel fetches used" : "; address loads used") << "\n";
  o
    << "    timestamps: period " << timestamp_period_ns << " ns, " << timestamp_valid_bits << " valid bits\n";
  return o.str();
}

DeviceCaps query_device(VkInstance instance, VkPhysicalDevice pd, uint32_t index) {
  DeviceCaps c;
  c.index = index;

  VkPhysicalDeviceSubgroupSizeControlProperties sgc_props{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_SUBGROUP_SIZE_CONTROL_PROPERTIES};
  VkPhysicalDeviceMaintenance4Properties m4_props{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_MAINTENANCE_4_PROPERTIES, &sgc_props};
  VkPhysicalDeviceMaintenance3Properties m3_props{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_MAINTENANCE_3_PROPERTIES, &m4_props};
  VkPhysicalDeviceSubgroupProperties sg_props{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_SUBGROUP_PROPERTIES, &m3_props};
  VkPhysicalDeviceDriverProperties driver{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_DRIVER_PROPERTIES, &sg_props};
  VkPhysicalDeviceProperties2 props{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_PROPERTIES_2, &driver};
  vkGetPhysicalDeviceProperties2(pd, &props);
  const auto& p = props.properties;
  c.name = p.deviceName;
  c.type = p.deviceType;
  c.vendor_id = p.vendorID;
  c.device_id = p.deviceID;
  c.api_version = p.apiVersion;
  c.driver_name = driver.driverName;
  c.driver_id = driver.driverID;
  c.driver_info = driver.driverInfo;
  c.max_storage_buffer_range = p.limits.maxStorageBufferRange;
  c.max_texel_buffer_elements = p.limits.maxTexelBufferElements;
  c.min_texel_buffer_offset_alignment = p.limits.minTexelBufferOffsetAlignment;
  c.max_memory_allocation_size = m3_props.maxMemoryAllocationSize;
  c.max_buffer_size = m4_props.maxBufferSize;
  c.max_shared_memory = p.limits.maxComputeSharedMemorySize;
  for (int k = 0; k < 3; ++k) {
    c.max_workgroup_size[k] = p.limits.maxComputeWorkGroupSize[k];
    c.max_workgroup_count[k] = p.limits.maxComputeWorkGroupCount[k];
  }
  c.max_workgroup_invocations = p.limits.maxComputeWorkGroupInvocations;
  c.max_push_constants = p.limits.maxPushConstantsSize;
  c.subgroup_size = sg_props.subgroupSize;
  c.subgroup_ops = sg_props.supportedOperations;
  c.subgroup_in_compute = (sg_props.supportedStages & VK_SHADER_STAGE_COMPUTE_BIT) != 0;
  c.min_subgroup_size = sgc_props.minSubgroupSize ? sgc_props.minSubgroupSize : c.subgroup_size;
  c.max_subgroup_size = sgc_props.maxSubgroupSize ? sgc_props.maxSubgroupSize : c.subgroup_size;
  c.timestamp_period_ns = p.limits.timestampPeriod;

  uint32_t ext_count = 0;
  vkEnumerateDeviceExtensionProperties(pd, nullptr, &ext_count, nullptr);
  std::vector<VkExtensionProperties> exts(ext_count);
  vkEnumerateDeviceExtensionProperties(pd, nullptr, &ext_count, exts.data());
  bool nv_extension = false, khr_extension = false;
  for (const auto& e : exts) {
    if (std::strcmp(e.extensionName, "VK_NV_cooperative_matrix") == 0) nv_extension = true;
    if (std::strcmp(e.extensionName, khr::kCooperativeMatrixExtension) == 0) khr_extension = true;
  }

  // A cooperative-matrix feature struct may be chained only where its extension exists.
  VkPhysicalDeviceCooperativeMatrixFeaturesNV nv_features{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_COOPERATIVE_MATRIX_FEATURES_NV};
  khr::CooperativeMatrixFeatures khr_features;
  void* fragment_features = nullptr;
  if (nv_extension) {
    nv_features.pNext = fragment_features;
    fragment_features = &nv_features;
  }
  if (khr_extension) {
    khr_features.pNext = fragment_features;
    fragment_features = &khr_features;
  }
  VkPhysicalDeviceVulkan13Features f13{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_3_FEATURES, fragment_features};
  VkPhysicalDeviceVulkan12Features f12{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_2_FEATURES, &f13};
  VkPhysicalDeviceVulkan11Features f11{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_1_FEATURES, &f12};
  VkPhysicalDeviceFeatures2 feats{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_FEATURES_2, &f11};
  vkGetPhysicalDeviceFeatures2(pd, &feats);
  c.buffer_device_address = f12.bufferDeviceAddress;
  c.shader_float16 = f12.shaderFloat16;
  c.storage_buffer_16bit = f11.storageBuffer16BitAccess;
  c.storage_buffer_8bit = f12.storageBuffer8BitAccess;
  c.shader_int64 = feats.features.shaderInt64;
  c.host_query_reset = f12.hostQueryReset;
  c.subgroup_size_control = f13.subgroupSizeControl && f13.computeFullSubgroups;
  c.vulkan_memory_model = f12.vulkanMemoryModel;
  c.nv_cooperative_matrix = nv_extension && nv_features.cooperativeMatrix;
  c.khr_cooperative_matrix = khr_extension && khr_features.cooperativeMatrix;
  if (khr_extension || nv_extension)
    c.cooperative_matrix_shapes = cooperative_matrix_shapes(instance, pd, khr_extension, nv_extension);

  VkPhysicalDeviceMemoryProperties mem;
  vkGetPhysicalDeviceMemoryProperties(pd, &mem);
  for (uint32_t h = 0; h < mem.memoryHeapCount; ++h)
    c.heaps.push_back({mem.memoryHeaps[h].size, (mem.memoryHeaps[h].flags & VK_MEMORY_HEAP_DEVICE_LOCAL_BIT) != 0});

  uint32_t qf_count = 0;
  vkGetPhysicalDeviceQueueFamilyProperties(pd, &qf_count, nullptr);
  std::vector<VkQueueFamilyProperties> qfs(qf_count);
  vkGetPhysicalDeviceQueueFamilyProperties(pd, &qf_count, qfs.data());
  // Prefer a compute-only family (async compute on GPUs), else any with compute.
  for (uint32_t q = 0; q < qf_count; ++q)
    if ((qfs[q].queueFlags & VK_QUEUE_COMPUTE_BIT) && !(qfs[q].queueFlags & VK_QUEUE_GRAPHICS_BIT) &&
        qfs[q].timestampValidBits) {
      c.compute_queue_family = q;
      break;
    }
  if (c.compute_queue_family == UINT32_MAX)
    for (uint32_t q = 0; q < qf_count; ++q)
      if (qfs[q].queueFlags & VK_QUEUE_COMPUTE_BIT) {
        c.compute_queue_family = q;
        break;
      }
  if (c.compute_queue_family != UINT32_MAX) c.timestamp_valid_bits = qfs[c.compute_queue_family].timestampValidBits;
  return c;
}

}  // namespace longstream::vk
