#pragma once
// VK_KHR_cooperative_matrix as the specification defines it: Debian 12's Vulkan headers
// (1.3.239) predate it, so its structs, enum values and entry point are declared here, once,
// under names of our own (no clash with newer headers that have them).
#include <vulkan/vulkan.h>

#include <cstdint>

namespace longstream::vk::khr {

inline constexpr const char* kCooperativeMatrixExtension = "VK_KHR_cooperative_matrix";
inline constexpr auto kFeaturesType = static_cast<VkStructureType>(1000506000);  // ..._COOPERATIVE_MATRIX_FEATURES_KHR
inline constexpr auto kPropertiesType = static_cast<VkStructureType>(1000506001);  // VK_..._COOPERATIVE_MATRIX_PROPERTIES_KHR

struct CooperativeMatrixFeatures {  // VkPhysicalDeviceCooperativeMatrixFeaturesKHR
  VkStructureType sType = kFeaturesType;
  void* pNext = nullptr;
  VkBool32 cooperativeMatrix = VK_FALSE;
  VkBool32 cooperativeMatrixRobustBufferAccess = VK_FALSE;
};

struct CooperativeMatrixProperties {  // VkCooperativeMatrixPropertiesKHR
  VkStructureType sType = kPropertiesType;
  void* pNext = nullptr;
  uint32_t MSize = 0, NSize = 0, KSize = 0;
  uint32_t AType = 0, BType = 0, CType = 0, ResultType = 0;  // VkComponentTypeKHR (the NV values are the same)
  VkBool32 saturatingAccumulation = VK_FALSE;
  uint32_t scope = 0;  // VkScopeKHR
};

using GetCooperativeMatrixProperties = VkResult(VKAPI_PTR*)(VkPhysicalDevice, uint32_t*, CooperativeMatrixProperties*);
inline constexpr const char* kGetCooperativeMatrixProperties = "vkGetPhysicalDeviceCooperativeMatrixPropertiesKHR";

// SPIR-V capability CooperativeMatrixKHR, which the KHR modules declare.
inline constexpr uint32_t kCooperativeMatrixCapability = 6022;

}  // namespace longstream::vk::khr
