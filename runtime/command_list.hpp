#pragma once
// A reusable command buffer: recorded once, submitted many times (one submit per graph
// run), with optional GPU timestamps around each dispatch.
#include <vulkan/vulkan.h>

#include <cstdint>
#include <vector>

#include "runtime/memory.hpp"

namespace longstream::vk {

class Device;

class CommandList {
 public:
  explicit CommandList(const Device& device);
  ~CommandList();
  CommandList(const CommandList&) = delete;
  CommandList& operator=(const CommandList&) = delete;

  // Starts recording. `timestamp_slots` > 0 reserves that many timestamp queries.
  void begin(uint32_t timestamp_slots = 0);
  void dispatch(VkPipeline pipeline, VkPipelineLayout layout, const void* push, uint32_t push_size,
                uint32_t gx, uint32_t gy, uint32_t gz);
  // Binds `set` as set 0 of `layout` for the dispatches that follow.
  void bind_set(VkPipelineLayout layout, VkDescriptorSet set);
  // Makes every earlier shader/transfer write visible to every later read or write.
  void barrier();
  void copy(const BufferSlice& src, VkDeviceSize src_offset, const BufferSlice& dst, VkDeviceSize dst_offset,
            VkDeviceSize bytes);
  void fill_zero(const BufferSlice& dst, VkDeviceSize offset, VkDeviceSize bytes);
  void timestamp(uint32_t slot);
  void end();

  // Submits and blocks until the device is done.
  void submit_and_wait();
  // Timestamps of the last run in nanoseconds (empty if none were recorded).
  std::vector<double> timestamps_ns() const;
  // The shortest of `runs` timed runs but the first (a warm-up), each between timestamps
  // 2r and 2r + 1, in ms; 0 when they were not recorded.
  double fastest_run_ms(uint32_t runs) const;
  bool recorded() const { return recorded_; }

 private:
  const Device& device_;
  VkCommandPool pool_ = VK_NULL_HANDLE;
  VkCommandBuffer cmd_ = VK_NULL_HANDLE;
  VkFence fence_ = VK_NULL_HANDLE;
  VkQueryPool queries_ = VK_NULL_HANDLE;
  uint32_t query_capacity_ = 0, query_count_ = 0;
  bool recorded_ = false;
  VkPipeline bound_ = VK_NULL_HANDLE;
};

}  // namespace longstream::vk
