#pragma once
// Everything a graph needs from Vulkan, in one place: the device, its memory pools and
// the pipeline library.
#include <memory>

#include "runtime/device.hpp"
#include "runtime/memory.hpp"
#include "runtime/pipeline.hpp"

namespace longstream::vk {

class Context {
 public:
  explicit Context(DeviceOptions options = {});
  Device& device() { return *device_; }
  const Device& device() const { return *device_; }
  MemoryPool& device_memory() { return *device_memory_; }
  MemoryPool& upload_memory() { return *upload_memory_; }
  MemoryPool& readback_memory() { return *readback_memory_; }
  PipelineLibrary& pipelines() { return *pipelines_; }

 private:
  std::unique_ptr<Device> device_;
  std::unique_ptr<MemoryPool> device_memory_, upload_memory_, readback_memory_;
  std::unique_ptr<PipelineLibrary> pipelines_;
};

}  // namespace longstream::vk
