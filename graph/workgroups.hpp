#pragma once
// Workgroup counts of a dispatch. (Which kernel an op uses is the device's
// vk::KernelPolicy, runtime/kernel_policy.hpp.)
#include <cstdint>

namespace longstream::graph {

// 1D dispatch of `invocations` over (x, y) groups within the device's group-count limits.
void split_groups(uint64_t invocations, uint32_t workgroup_size, uint32_t groups[3]);

}  // namespace longstream::graph
