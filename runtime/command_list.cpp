#include "runtime/command_list.hpp"

#include "runtime/device.hpp"
#include "runtime/vk_error.hpp"

namespace longstream::vk {

CommandList::CommandList(const Device& device) : device_(device) {
  VkCommandPoolCreateInfo pi{VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO};
  pi.flags = VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT;
  pi.queueFamilyIndex = device.caps().compute_queue_family;
  check(vkCreateCommandPool(device.handle(), &pi, nullptr, &pool_), "vkCreateCommandPool");
  VkCommandBufferAllocateInfo ai{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
  ai.commandPool = pool_;
  ai.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
  ai.commandBufferCount = 1;
  check(vkAllocateCommandBuffers(device.handle(), &ai, &cmd_), "vkAllocateCommandBuffers");
  VkFenceCreateInfo fi{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
  check(vkCreateFence(device.handle(), &fi, nullptr, &fence_), "vkCreateFence");
}

CommandList::~CommandList() {
  if (queries_) vkDestroyQueryPool(device_.handle(), queries_, nullptr);
  vkDestroyFence(device_.handle(), fence_, nullptr);
  vkDestroyCommandPool(device_.handle(), pool_, nullptr);
}

void CommandList::begin(uint32_t timestamp_slots) {
  if (timestamp_slots && device_.caps().timestamp_valid_bits == 0) timestamp_slots = 0;
  if (timestamp_slots > query_capacity_) {
    if (queries_) vkDestroyQueryPool(device_.handle(), queries_, nullptr);
    VkQueryPoolCreateInfo qi{VK_STRUCTURE_TYPE_QUERY_POOL_CREATE_INFO};
    qi.queryType = VK_QUERY_TYPE_TIMESTAMP;
    qi.queryCount = timestamp_slots;
    check(vkCreateQueryPool(device_.handle(), &qi, nullptr, &queries_), "vkCreateQueryPool");
    query_capacity_ = timestamp_slots;
  }
  query_count_ = timestamp_slots;
  check(vkResetCommandBuffer(cmd_, 0), "vkResetCommandBuffer");
  VkCommandBufferBeginInfo bi{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
  check(vkBeginCommandBuffer(cmd_, &bi), "vkBeginCommandBuffer");
  if (query_count_) vkCmdResetQueryPool(cmd_, queries_, 0, query_count_);
  bound_ = VK_NULL_HANDLE;
  recorded_ = false;
}

void CommandList::dispatch(VkPipeline pipeline, VkPipelineLayout layout, const void* push, uint32_t push_size,
                           uint32_t gx, uint32_t gy, uint32_t gz) {
  if (pipeline != bound_) {
    vkCmdBindPipeline(cmd_, VK_PIPELINE_BIND_POINT_COMPUTE, pipeline);
    bound_ = pipeline;
  }
  if (push_size) vkCmdPushConstants(cmd_, layout, VK_SHADER_STAGE_COMPUTE_BIT, 0, push_size, push);
  vkCmdDispatch(cmd_, gx, gy, gz);
}

void CommandList::bind_set(VkPipelineLayout layout, VkDescriptorSet set) {
  vkCmdBindDescriptorSets(cmd_, VK_PIPELINE_BIND_POINT_COMPUTE, layout, 0, 1, &set, 0, nullptr);
}

void CommandList::barrier() {
  VkMemoryBarrier mb{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
  mb.srcAccessMask = VK_ACCESS_SHADER_WRITE_BIT | VK_ACCESS_TRANSFER_WRITE_BIT;
  mb.dstAccessMask = VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT | VK_ACCESS_TRANSFER_READ_BIT |
                     VK_ACCESS_TRANSFER_WRITE_BIT;
  VkPipelineStageFlags stages = VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT;
  vkCmdPipelineBarrier(cmd_, stages, stages, 0, 1, &mb, 0, nullptr, 0, nullptr);
}

void CommandList::copy(const BufferSlice& src, VkDeviceSize src_offset, const BufferSlice& dst,
                       VkDeviceSize dst_offset, VkDeviceSize bytes) {
  if (!bytes) return;
  VkBufferCopy region{src.offset + src_offset, dst.offset + dst_offset, bytes};
  vkCmdCopyBuffer(cmd_, src.buffer, dst.buffer, 1, &region);
}

void CommandList::fill_zero(const BufferSlice& dst, VkDeviceSize offset, VkDeviceSize bytes) {
  if (!bytes) return;
  vkCmdFillBuffer(cmd_, dst.buffer, dst.offset + offset, (bytes + 3) / 4 * 4, 0);
}

void CommandList::timestamp(uint32_t slot) {
  if (slot < query_count_) vkCmdWriteTimestamp(cmd_, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT, queries_, slot);
}

void CommandList::end() {
  check(vkEndCommandBuffer(cmd_), "vkEndCommandBuffer");
  recorded_ = true;
}

void CommandList::submit_and_wait() {
  VkSubmitInfo si{VK_STRUCTURE_TYPE_SUBMIT_INFO};
  si.commandBufferCount = 1;
  si.pCommandBuffers = &cmd_;
  check(vkResetFences(device_.handle(), 1, &fence_), "vkResetFences");
  check(vkQueueSubmit(device_.queue(), 1, &si, fence_), "vkQueueSubmit");
  check(vkWaitForFences(device_.handle(), 1, &fence_, VK_TRUE, UINT64_MAX), "vkWaitForFences");
}

double CommandList::fastest_run_ms(uint32_t runs) const {
  const std::vector<double> ns = timestamps_ns();
  if (ns.size() < 2 * size_t(runs)) return 0;
  double best = 0;
  for (uint32_t r = 1; r < runs; ++r) {
    const double ms = (ns[2 * r + 1] - ns[2 * r]) / 1e6;
    if (r == 1 || ms < best) best = ms;
  }
  return best;
}

std::vector<double> CommandList::timestamps_ns() const {
  std::vector<double> out;
  if (!query_count_) return out;
  std::vector<uint64_t> raw(query_count_);
  VkResult r = vkGetQueryPoolResults(device_.handle(), queries_, 0, query_count_, raw.size() * 8, raw.data(), 8,
                                     VK_QUERY_RESULT_64_BIT | VK_QUERY_RESULT_WAIT_BIT);
  if (r != VK_SUCCESS) return out;
  uint32_t bits = device_.caps().timestamp_valid_bits;
  uint64_t mask = bits >= 64 ? ~0ull : ((1ull << bits) - 1);
  out.resize(query_count_);
  for (uint32_t i = 0; i < query_count_; ++i) out[i] = double(raw[i] & mask) * device_.caps().timestamp_period_ns;
  return out;
}

}  // namespace longstream::vk
