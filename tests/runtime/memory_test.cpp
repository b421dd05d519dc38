#include <gtest/gtest.h>

#include <cstring>

#include "runtime/transfer.hpp"
#include "runtime/vk_error.hpp"
#include "tests/support/device_fixture.hpp"

namespace longstream::vk {
namespace {

using testing::DeviceTest;

TEST_F(DeviceTest, ArenaSubAllocatesAndReusesFreedSpace) {
  MemoryPool pool(ctx().device(), MemoryKind::DeviceLocal, 4ull << 20);
  Allocation a = pool.allocate(1000);
  Allocation b = pool.allocate(3000, 256);
  EXPECT_EQ(pool.stats().blocks, 1u);
  EXPECT_EQ(a.slice().buffer, b.slice().buffer);  // one VkDeviceMemory, one VkBuffer
  EXPECT_EQ(b.slice().offset % 256, 0u);
  EXPECT_GE(b.slice().offset, a.slice().offset + 1000);
  VkDeviceSize a_offset = a.slice().offset;
  a.reset();
  Allocation c = pool.allocate(512);
  EXPECT_EQ(c.slice().offset, a_offset);  // first fit reuses the hole
  b.reset();
  c.reset();
  EXPECT_EQ(pool.stats().used_bytes, 0u);
  Allocation whole = pool.allocate(4ull << 20);  // coalesced back into one range
  EXPECT_EQ(pool.stats().blocks, 1u);
}

TEST_F(DeviceTest, RequestLargerThanBlockGetsItsOwnBlock) {
  MemoryPool pool(ctx().device(), MemoryKind::DeviceLocal, 1ull << 20);
  Allocation big = pool.allocate(3ull << 20);
  EXPECT_GE(big.slice().size, 3ull << 20);
  EXPECT_EQ(pool.stats().blocks, 1u);
}

TEST_F(DeviceTest, AllocationOverTheDeviceLimitIsAClearError) {
  MemoryPool pool(ctx().device(), MemoryKind::DeviceLocal);
  VkDeviceSize too_big = ctx().device().caps().max_memory_allocation_size + (1ull << 20);
  try {
    pool.allocate(too_big);
    FAIL() << "expected an error";
  } catch (const DeviceUnsupported& e) {
    EXPECT_NE(std::string(e.what()).find("exceeds the device limit"), std::string::npos);
  }
}

TEST_F(DeviceTest, UploadDownloadRoundTrip) {
  Allocation a = ctx().device_memory().allocate(40 << 20);  // over one staging chunk
  std::vector<uint32_t> data((40 << 20) / 4);
  for (size_t i = 0; i < data.size(); ++i) data[i] = static_cast<uint32_t>(i * 2654435761u);
  upload_bytes(ctx(), a.slice(), 0, data.data(), data.size() * 4);
  std::vector<uint32_t> back(data.size());
  download_bytes(ctx(), a.slice(), 0, back.data(), back.size() * 4);
  EXPECT_EQ(0, std::memcmp(data.data(), back.data(), data.size() * 4));
}

}  // namespace
}  // namespace longstream::vk
