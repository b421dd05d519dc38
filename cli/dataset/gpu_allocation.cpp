#include "cli/dataset/gpu_allocation.hpp"

#include <algorithm>
#include <charconv>
#include <stdexcept>

namespace longstream::cli {

namespace {

constexpr const char* kVariables[] = {"CUDA_VISIBLE_DEVICES", "GPU_DEVICE_ORDINAL", "ROCR_VISIBLE_DEVICES"};

std::string listing(const std::vector<vk::DeviceCaps>& devices) {
  std::string s;
  for (const auto& d : devices)
    s += (s.empty() ? "" : ", ") + std::to_string(d.index) + ": " + d.name + " (" + d.type_name() + ")";
  return s.empty() ? "none" : s;
}

}  // namespace

GpuAllocation allocated_devices(const EnvLookup& env, const std::vector<vk::DeviceCaps>& devices) {
  GpuAllocation a;
  for (const char* name : kVariables) {
    if (const char* v = env(name)) {
      a.variable = name;
      a.value = v;
      break;
    }
  }
  if (a.variable.empty())
    throw std::invalid_argument("--devices allocated: none of CUDA_VISIBLE_DEVICES, GPU_DEVICE_ORDINAL, "
                                "ROCR_VISIBLE_DEVICES is set (ask the scheduler for GPUs, e.g. sbatch --gres=gpu:1)");
  const std::string where = "--devices allocated: " + a.variable + "=" + a.value;
  if (a.value.empty()) throw std::invalid_argument(where + ": the allocation lists no GPU");
  std::vector<const vk::DeviceCaps*> gpus;  // what the ordinals count
  for (const auto& d : devices)
    if (d.type != VK_PHYSICAL_DEVICE_TYPE_CPU) gpus.push_back(&d);
  size_t start = 0;
  while (start <= a.value.size()) {
    const size_t comma = std::min(a.value.find(',', start), a.value.size());
    const std::string entry = a.value.substr(start, comma - start);
    size_t k = 0;
    const auto [end, ec] = std::from_chars(entry.data(), entry.data() + entry.size(), k);
    if (entry.empty() || ec != std::errc() || end != entry.data() + entry.size())
      throw std::invalid_argument(where + ": '" + entry + "' is not a GPU ordinal (GPU UUIDs are not read)");
    if (k >= gpus.size())
      throw std::invalid_argument(where + ": names GPU " + entry + ", but Vulkan lists " + std::to_string(gpus.size()) +
                                  " GPU(s) (devices: " + listing(devices) + ")");
    a.devices.push_back(int(gpus[k]->index));
    start = comma + 1;
  }
  return a;
}

}  // namespace longstream::cli
