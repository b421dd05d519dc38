#include <gtest/gtest.h>

#include "runtime/device_catalog.hpp"
#include "runtime/vk_error.hpp"
#include "tests/support/device_fixture.hpp"

namespace longstream::vk {
namespace {

using testing::DeviceTest;

TEST_F(DeviceTest, QueriesLimitsTheEngineDependsOn) {
  const DeviceCaps& caps = ctx().device().caps();
  EXPECT_FALSE(caps.name.empty());
  EXPECT_GT(caps.max_storage_buffer_range, 0u);
  EXPECT_GT(caps.max_memory_allocation_size, 0u);
  EXPECT_GE(caps.max_shared_memory, 16384u);
  EXPECT_GE(caps.max_workgroup_invocations, 128u);
  EXPECT_GE(caps.max_push_constants, 128u);
  EXPECT_GT(caps.subgroup_size, 0u);
  EXPECT_TRUE(caps.buffer_device_address);
  EXPECT_TRUE(ctx().device().instance().validation_enabled());
  std::string text = caps.describe();
  EXPECT_NE(text.find("maxStorageBufferRange"), std::string::npos);
  EXPECT_NE(text.find("subgroup size"), std::string::npos);
}

TEST(DeviceChoice, PrefersDiscreteThenIntegratedThenVirtualThenCpu) {
  std::vector<DeviceCaps> devices(4);
  const VkPhysicalDeviceType types[] = {VK_PHYSICAL_DEVICE_TYPE_CPU, VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU,
                                        VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU, VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU};
  const char* names[] = {"llvmpipe", "virtio", "Intel UHD", "NVIDIA H100"};
  for (uint32_t i = 0; i < 4; ++i) {
    devices[i].index = i;
    devices[i].type = types[i];
    devices[i].name = names[i];
    devices[i].compute_queue_family = 0;
  }
  EXPECT_EQ(choose_device(devices, "").name, "NVIDIA H100");
  devices.pop_back();
  EXPECT_EQ(choose_device(devices, "").name, "Intel UHD");
  devices.pop_back();
  EXPECT_EQ(choose_device(devices, "").name, "virtio");
  devices.pop_back();
  EXPECT_EQ(choose_device(devices, "").name, "llvmpipe");
}

TEST(DeviceChoice, OverrideByIndexOrNameSubstring) {
  std::vector<DeviceCaps> devices(2);
  devices[0] = {};
  devices[0].index = 0;
  devices[0].name = "llvmpipe (LLVM 15)";
  devices[0].type = VK_PHYSICAL_DEVICE_TYPE_CPU;
  devices[0].compute_queue_family = 0;
  devices[1] = devices[0];
  devices[1].index = 1;
  devices[1].name = "AMD Radeon";
  devices[1].type = VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU;
  EXPECT_EQ(choose_device(devices, "0").name, "llvmpipe (LLVM 15)");
  EXPECT_EQ(choose_device(devices, "LLVMPIPE").index, 0u);
  EXPECT_EQ(choose_device(devices, "radeon").index, 1u);
  try {
    choose_device(devices, "nvidia");
    FAIL() << "expected DeviceUnsupported";
  } catch (const DeviceUnsupported& e) {
    EXPECT_NE(std::string(e.what()).find("no Vulkan device matches 'nvidia'"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("AMD Radeon"), std::string::npos);
  }
}

TEST(VulkanError, NamesTheResultAndOperation) {
  VulkanError e("vkAllocateMemory", VK_ERROR_OUT_OF_DEVICE_MEMORY);
  EXPECT_NE(std::string(e.what()).find("VK_ERROR_OUT_OF_DEVICE_MEMORY"), std::string::npos);
  EXPECT_NE(std::string(e.what()).find("vkAllocateMemory"), std::string::npos);
}

}  // namespace
}  // namespace longstream::vk
