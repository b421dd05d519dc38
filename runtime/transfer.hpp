#pragma once
// One-off copies between host memory and device buffers through staging memory, in
// chunks (so a 4 GiB weight set needs only a small staging buffer). For loading
// weights and tests; per-frame traffic goes through a recorded graph instead.
#include <cstddef>
#include <cstdint>

#include "runtime/context.hpp"

namespace longstream::vk {

void upload_bytes(Context& ctx, const BufferSlice& dst, uint64_t dst_offset, const void* src, size_t bytes);
void download_bytes(Context& ctx, const BufferSlice& src, uint64_t src_offset, void* dst, size_t bytes);
void zero_bytes(Context& ctx, const BufferSlice& dst, uint64_t dst_offset, size_t bytes);

}  // namespace longstream::vk
