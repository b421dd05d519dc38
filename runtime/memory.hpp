#pragma once
// Device memory: large VkDeviceMemory blocks, each bound to one VkBuffer, sub-allocated
// first-fit with coalescing (never one vkAllocateMemory per tensor). Kernels address
// tensors by buffer device address, so a tensor may exceed maxStorageBufferRange: no
// descriptor binding ever covers it (see docs/architecture.md).
#include <vulkan/vulkan.h>

#include <cstdint>
#include <map>
#include <memory>
#include <vector>

namespace longstream::vk {

class Device;

enum class MemoryKind {
  DeviceLocal,  // tensors, weights, caches
  Upload,       // host-visible, write-combined: staging for uploads
  Readback,     // host-visible, cached when possible: staging for downloads
};

struct BufferSlice {
  VkBuffer buffer = VK_NULL_HANDLE;
  VkDeviceSize offset = 0;
  VkDeviceSize size = 0;
  VkDeviceAddress address = 0;
  uint8_t* mapped = nullptr;  // host pointer for Upload / Readback memory
};

struct MemoryStats {
  uint64_t reserved_bytes = 0;  // sum of vkAllocateMemory sizes
  uint64_t used_bytes = 0;      // sub-allocated right now
  uint64_t peak_used_bytes = 0;
  uint32_t blocks = 0;
};

class MemoryPool;

// Owns one sub-allocation; frees it on destruction.
class Allocation {
 public:
  Allocation() = default;
  Allocation(MemoryPool* pool, uint32_t block, BufferSlice slice) : pool_(pool), block_(block), slice_(slice) {}
  Allocation(Allocation&& o) noexcept { *this = std::move(o); }
  Allocation& operator=(Allocation&& o) noexcept;
  ~Allocation() { reset(); }
  void reset();
  const BufferSlice& slice() const { return slice_; }
  explicit operator bool() const { return pool_ != nullptr; }

 private:
  MemoryPool* pool_ = nullptr;
  uint32_t block_ = 0;
  BufferSlice slice_{};
};

class MemoryPool {
 public:
  MemoryPool(const Device& device, MemoryKind kind, VkDeviceSize block_size = 256ull << 20);
  ~MemoryPool();
  MemoryPool(const MemoryPool&) = delete;
  MemoryPool& operator=(const MemoryPool&) = delete;

  // Throws VulkanError (out of device memory) or DeviceUnsupported (over the device's
  // allocation or buffer size limit) with the requested size in the message.
  Allocation allocate(VkDeviceSize size, VkDeviceSize alignment = 256);
  const MemoryStats& stats() const { return stats_; }
  MemoryKind kind() const { return kind_; }

 private:
  friend class Allocation;
  struct Block {
    VkDeviceMemory memory = VK_NULL_HANDLE;
    VkBuffer buffer = VK_NULL_HANDLE;
    VkDeviceSize size = 0;
    VkDeviceAddress address = 0;
    uint8_t* mapped = nullptr;
    std::map<VkDeviceSize, VkDeviceSize> free;  // offset -> size
  };
  void release(uint32_t block, VkDeviceSize offset, VkDeviceSize size);
  uint32_t create_block(VkDeviceSize size);

  const Device& device_;
  MemoryKind kind_;
  VkDeviceSize block_size_;
  std::vector<std::unique_ptr<Block>> blocks_;
  MemoryStats stats_;
};

}  // namespace longstream::vk
