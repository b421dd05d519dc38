#pragma once
// `run --dataset --devices allocated`: the GPUs a scheduler gave this job, as Vulkan device
// indices. Slurm (--gres=gpu:N) and most launchers name them in CUDA_VISIBLE_DEVICES
// (Slurm sets GPU_DEVICE_ORDINAL and ROCR_VISIBLE_DEVICES to the same list): ordinals of
// the GPUs this process can see, which for Vulkan are its non-CPU devices in the order of
// `longstream devices`. docs/datasets.md ("GPUs of a Slurm task") says what Slurm sets.
#include <functional>
#include <string>
#include <vector>

#include "runtime/device_info.hpp"

namespace longstream::cli {

struct GpuAllocation {
  std::string variable, value;  // where it was read, e.g. CUDA_VISIBLE_DEVICES=1,3
  std::vector<int> devices;     // Vulkan device indices, in the allocation's order
};

using EnvLookup = std::function<const char*(const char*)>;

// The first set of CUDA_VISIBLE_DEVICES, GPU_DEVICE_ORDINAL, ROCR_VISIBLE_DEVICES, read as
// comma-separated ordinals into `devices`' GPUs. Throws std::invalid_argument with one line
// when none is set, the list is empty or not ordinals (UUIDs, Slurm's "NoDevFiles"), or an
// ordinal has no Vulkan GPU.
GpuAllocation allocated_devices(const EnvLookup& env, const std::vector<vk::DeviceCaps>& devices);

}  // namespace longstream::cli
