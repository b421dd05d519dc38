#include "runtime/context.hpp"

namespace longstream::vk {

Context::Context(DeviceOptions options) {
  device_ = std::make_unique<Device>(options);
  device_memory_ = std::make_unique<MemoryPool>(*device_, MemoryKind::DeviceLocal);
  upload_memory_ = std::make_unique<MemoryPool>(*device_, MemoryKind::Upload, 64ull << 20);
  readback_memory_ = std::make_unique<MemoryPool>(*device_, MemoryKind::Readback, 64ull << 20);
  pipelines_ = std::make_unique<PipelineLibrary>(*device_);
}

}  // namespace longstream::vk
