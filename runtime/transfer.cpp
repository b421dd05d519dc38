#include "runtime/transfer.hpp"

#include <algorithm>
#include <cstring>

#include "runtime/command_list.hpp"

namespace longstream::vk {
namespace {
constexpr size_t kChunk = 32ull << 20;
}

void upload_bytes(Context& ctx, const BufferSlice& dst, uint64_t dst_offset, const void* src, size_t bytes) {
  if (!bytes) return;
  Allocation staging = ctx.upload_memory().allocate(std::min(bytes, kChunk));
  CommandList cmd(ctx.device());
  for (size_t done = 0; done < bytes;) {
    size_t n = std::min(kChunk, bytes - done);
    std::memcpy(staging.slice().mapped, static_cast<const uint8_t*>(src) + done, n);
    cmd.begin();
    cmd.copy(staging.slice(), 0, dst, dst_offset + done, n);
    cmd.end();
    cmd.submit_and_wait();
    done += n;
  }
}

void download_bytes(Context& ctx, const BufferSlice& src, uint64_t src_offset, void* dst, size_t bytes) {
  if (!bytes) return;
  Allocation staging = ctx.readback_memory().allocate(std::min(bytes, kChunk));
  CommandList cmd(ctx.device());
  for (size_t done = 0; done < bytes;) {
    size_t n = std::min(kChunk, bytes - done);
    cmd.begin();
    cmd.copy(src, src_offset + done, staging.slice(), 0, n);
    cmd.end();
    cmd.submit_and_wait();
    std::memcpy(static_cast<uint8_t*>(dst) + done, staging.slice().mapped, n);
    done += n;
  }
}

void zero_bytes(Context& ctx, const BufferSlice& dst, uint64_t dst_offset, size_t bytes) {
  CommandList cmd(ctx.device());
  cmd.begin();
  cmd.fill_zero(dst, dst_offset, bytes);
  cmd.end();
  cmd.submit_and_wait();
}

}  // namespace longstream::vk
