#include "runtime/memory.hpp"

#include <algorithm>
#include <string>

#include "runtime/device.hpp"
#include "runtime/vk_error.hpp"

namespace longstream::vk {

Allocation& Allocation::operator=(Allocation&& o) noexcept {
  if (this != &o) {
    reset();
    pool_ = o.pool_;
    block_ = o.block_;
    slice_ = o.slice_;
    o.pool_ = nullptr;
  }
  return *this;
}

void Allocation::reset() {
  if (pool_) pool_->release(block_, slice_.offset, slice_.size);
  pool_ = nullptr;
  slice_ = {};
}

MemoryPool::MemoryPool(const Device& device, MemoryKind kind, VkDeviceSize block_size)
    : device_(device), kind_(kind) {
  const auto& caps = device.caps();
  VkDeviceSize limit = std::min<VkDeviceSize>(caps.max_memory_allocation_size, caps.max_buffer_size);
  block_size_ = std::min(block_size, limit);
}

MemoryPool::~MemoryPool() {
  for (auto& b : blocks_) {
    if (b->mapped) vkUnmapMemory(device_.handle(), b->memory);
    vkDestroyBuffer(device_.handle(), b->buffer, nullptr);
    vkFreeMemory(device_.handle(), b->memory, nullptr);
  }
}

uint32_t MemoryPool::create_block(VkDeviceSize size) {
  const auto& caps = device_.caps();
  VkDeviceSize limit = std::min<VkDeviceSize>(caps.max_memory_allocation_size, caps.max_buffer_size);
  if (size > limit)
    throw DeviceUnsupported("a single allocation of " + std::to_string(size >> 20) + " MiB exceeds the device limit of " +
                            std::to_string(limit >> 20) + " MiB on " + caps.name);
  auto block = std::make_unique<Block>();
  block->size = size;
  VkBufferCreateInfo bi{VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO};
  bi.size = size;
  // Texel-buffer use: the CPU GEMM reads its operands through texel views (graph::TexelView).
  bi.usage = VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_SRC_BIT |
             VK_BUFFER_USAGE_TRANSFER_DST_BIT | VK_BUFFER_USAGE_SHADER_DEVICE_ADDRESS_BIT |
             VK_BUFFER_USAGE_UNIFORM_TEXEL_BUFFER_BIT;
  bi.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
  check(vkCreateBuffer(device_.handle(), &bi, nullptr, &block->buffer), "vkCreateBuffer");
  VkMemoryRequirements req;
  vkGetBufferMemoryRequirements(device_.handle(), block->buffer, &req);
  VkMemoryPropertyFlags required = 0, preferred = 0;
  switch (kind_) {
    case MemoryKind::DeviceLocal: required = VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT; break;
    case MemoryKind::Upload:
      required = VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT;
      break;
    case MemoryKind::Readback:
      required = VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT;
      preferred = VK_MEMORY_PROPERTY_HOST_CACHED_BIT;
      break;
  }
  VkMemoryAllocateFlagsInfo flags{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_FLAGS_INFO};
  flags.flags = VK_MEMORY_ALLOCATE_DEVICE_ADDRESS_BIT;
  VkMemoryAllocateInfo ai{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO, &flags};
  ai.allocationSize = req.size;
  ai.memoryTypeIndex = device_.find_memory_type(req.memoryTypeBits, required, preferred);
  VkResult r = vkAllocateMemory(device_.handle(), &ai, nullptr, &block->memory);
  if (r != VK_SUCCESS) {
    vkDestroyBuffer(device_.handle(), block->buffer, nullptr);
    throw VulkanError("vkAllocateMemory of " + std::to_string(req.size >> 20) + " MiB (" +
                          std::to_string(stats_.reserved_bytes >> 20) + " MiB already reserved)",
                      r);
  }
  check(vkBindBufferMemory(device_.handle(), block->buffer, block->memory, 0), "vkBindBufferMemory");
  VkBufferDeviceAddressInfo addr{VK_STRUCTURE_TYPE_BUFFER_DEVICE_ADDRESS_INFO};
  addr.buffer = block->buffer;
  block->address = vkGetBufferDeviceAddress(device_.handle(), &addr);
  if (kind_ != MemoryKind::DeviceLocal)
    check(vkMapMemory(device_.handle(), block->memory, 0, VK_WHOLE_SIZE, 0, reinterpret_cast<void**>(&block->mapped)),
          "vkMapMemory");
  block->free[0] = size;
  stats_.reserved_bytes += req.size;
  stats_.blocks++;
  blocks_.push_back(std::move(block));
  return static_cast<uint32_t>(blocks_.size() - 1);
}

Allocation MemoryPool::allocate(VkDeviceSize size, VkDeviceSize alignment) {
  size = std::max<VkDeviceSize>(size, 1);
  size = (size + alignment - 1) / alignment * alignment;
  auto try_block = [&](uint32_t bi) -> Allocation {
    Block& b = *blocks_[bi];
    for (auto it = b.free.begin(); it != b.free.end(); ++it) {
      VkDeviceSize start = (it->first + alignment - 1) / alignment * alignment;
      VkDeviceSize end = it->first + it->second;
      if (start + size > end) continue;
      VkDeviceSize free_off = it->first, free_size = it->second;
      b.free.erase(it);
      if (start > free_off) b.free[free_off] = start - free_off;
      if (start + size < free_off + free_size) b.free[start + size] = free_off + free_size - (start + size);
      stats_.used_bytes += size;
      stats_.peak_used_bytes = std::max(stats_.peak_used_bytes, stats_.used_bytes);
      BufferSlice s{b.buffer, start, size, b.address + start, b.mapped ? b.mapped + start : nullptr};
      return Allocation(this, bi, s);
    }
    return Allocation();
  };
  for (uint32_t i = 0; i < blocks_.size(); ++i)
    if (auto a = try_block(i)) return a;
  uint32_t bi = create_block(std::max(block_size_, size));
  Allocation a = try_block(bi);
  if (!a) throw DeviceUnsupported("internal: fresh memory block cannot hold the request");
  return a;
}

void MemoryPool::release(uint32_t bi, VkDeviceSize offset, VkDeviceSize size) {
  Block& b = *blocks_[bi];
  stats_.used_bytes -= size;
  auto [it, inserted] = b.free.emplace(offset, size);
  (void)inserted;
  // Coalesce with neighbours.
  if (auto next = std::next(it); next != b.free.end() && it->first + it->second == next->first) {
    it->second += next->second;
    b.free.erase(next);
  }
  if (it != b.free.begin()) {
    auto prev = std::prev(it);
    if (prev->first + prev->second == it->first) {
      prev->second += it->second;
      b.free.erase(it);
    }
  }
}

}  // namespace longstream::vk
