// `run --dataset --devices allocated` (cli/dataset/gpu_allocation.hpp): the variables a
// Slurm task gets with --gres=gpu:N, as fake environments, mapped onto a fake device list
// with a CPU driver among the GPUs.
#include <gtest/gtest.h>

#include <map>
#include <string>

#include "cli/dataset/gpu_allocation.hpp"

namespace {

using longstream::cli::allocated_devices;
using longstream::cli::EnvLookup;
using longstream::vk::DeviceCaps;

DeviceCaps device(uint32_t index, const std::string& name, VkPhysicalDeviceType type) {
  DeviceCaps d;
  d.index = index;
  d.name = name;
  d.type = type;
  return d;
}

// lavapipe enumerated first, then two GPUs: ordinals count the GPUs only.
const std::vector<DeviceCaps> kDevices{device(0, "llvmpipe", VK_PHYSICAL_DEVICE_TYPE_CPU),
                                       device(1, "GPU A", VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU),
                                       device(2, "GPU B", VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU)};

EnvLookup env(std::map<std::string, std::string> vars) {
  return [vars = std::move(vars)](const char* name) -> const char* {
    const auto it = vars.find(name);
    return it == vars.end() ? nullptr : it->second.c_str();
  };
}

std::string error_of(const EnvLookup& e, const std::vector<DeviceCaps>& devices = kDevices) {
  try {
    allocated_devices(e, devices);
  } catch (const std::invalid_argument& x) {
    return x.what();
  }
  return "";
}

TEST(GpuAllocation, SlurmsVariablesMapToTheVulkanGpus) {
  // What a task of `sbatch --gres=gpu:1` got on a two-GPU node (the scheduler test's cluster
  // prints the same set): SLURM_JOB_GPUS is the node's global index, not read.
  auto a = allocated_devices(env({{"CUDA_VISIBLE_DEVICES", "1"}, {"GPU_DEVICE_ORDINAL", "1"},
                                  {"ROCR_VISIBLE_DEVICES", "1"}, {"SLURM_JOB_GPUS", "1"}}),
                             kDevices);
  EXPECT_EQ(a.devices, std::vector<int>({2}));
  EXPECT_EQ(a.variable + "=" + a.value, "CUDA_VISIBLE_DEVICES=1");
  // --gres=gpu:2, in the allocation's order; GPU_DEVICE_ORDINAL alone (no CUDA variable).
  EXPECT_EQ(allocated_devices(env({{"CUDA_VISIBLE_DEVICES", "1,0"}}), kDevices).devices, std::vector<int>({2, 1}));
  a = allocated_devices(env({{"GPU_DEVICE_ORDINAL", "0"}}), kDevices);
  EXPECT_EQ(a.devices, std::vector<int>({1}));
  EXPECT_EQ(a.variable, "GPU_DEVICE_ORDINAL");
  EXPECT_EQ(allocated_devices(env({{"ROCR_VISIBLE_DEVICES", "0,1"}}), kDevices).devices, std::vector<int>({1, 2}));
}

TEST(GpuAllocation, AnAllocationThatNamesNoUsableGpuIsOneClearError) {
  EXPECT_NE(error_of(env({{"SLURM_JOB_GPUS", "0"}})).find("none of CUDA_VISIBLE_DEVICES"), std::string::npos);
  EXPECT_NE(error_of(env({{"CUDA_VISIBLE_DEVICES", ""}})).find("lists no GPU"), std::string::npos);
  EXPECT_NE(error_of(env({{"CUDA_VISIBLE_DEVICES", "NoDevFiles"}})).find("'NoDevFiles' is not a GPU ordinal"),
            std::string::npos);
  EXPECT_NE(error_of(env({{"CUDA_VISIBLE_DEVICES", "GPU-8c3a1d2e-0000-0000-0000-000000000000"}})).find("UUIDs"),
            std::string::npos);
  EXPECT_NE(error_of(env({{"CUDA_VISIBLE_DEVICES", "0,,1"}})).find("'' is not a GPU ordinal"), std::string::npos);
  const std::string e = error_of(env({{"CUDA_VISIBLE_DEVICES", "2"}}));
  EXPECT_NE(e.find("CUDA_VISIBLE_DEVICES=2: names GPU 2, but Vulkan lists 2 GPU(s)"), std::string::npos) << e;
  EXPECT_NE(e.find("0: llvmpipe (CPU)"), std::string::npos) << e;
  // Only a CPU driver (CI): the allocation cannot be served.
  EXPECT_NE(error_of(env({{"CUDA_VISIBLE_DEVICES", "0"}}), {kDevices[0]}).find("Vulkan lists 0 GPU(s)"),
            std::string::npos);
}

}  // namespace
