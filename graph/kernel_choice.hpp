#pragma once
// Which kernel family suits the device. CPU Vulkan (lavapipe) favours register-blocked
// kernels without shared memory; GPUs favour shared-memory tiles. Overridable for
// debugging with LONGSTREAM_GEMM=regblock|regblock-nosubgroups|tiled (the second is the
// register-blocked fallback for devices without subgroup shuffles).
#include <cstdint>

namespace longstream::vk {
class Device;
}

namespace longstream::graph {

enum class GemmStrategy { RegisterBlocked, RegisterBlockedNoSubgroups, SharedTiled };

GemmStrategy gemm_strategy(const vk::Device& device);
// 1D dispatch of `invocations` over (x, y) groups within the device's group-count limits.
void split_groups(uint64_t invocations, uint32_t workgroup_size, uint32_t groups[3]);

}  // namespace longstream::graph
