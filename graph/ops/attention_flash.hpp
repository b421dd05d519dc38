#pragma once
// The fused flash-attention kernel (shaders/attention_flash.comp) as one node of
// ops::attention: cooperative-matrix fragments, real (attention=flash) or emulated
// (attention=flash-emulated). Its tile sizes come from the fragment shape, the head
// dimension and the device's shared memory.
#include <cstdint>

#include "graph/graph.hpp"

namespace longstream::graph::ops {

struct FlashTiling {
  uint32_t m = 16, n = 16, k = 16;  // fragment shape: D (m x n) += A (m x k) * B (k x n)
  uint32_t lanes = 0;               // subgroup size = lanes per fragment
  uint32_t padded_dim = 0;          // head dimension rounded up to a multiple of n and k
  uint32_t tile_keys = 0;           // keys per shared K/V tile
  uint32_t subgroups = 0;           // query fragments (of m queries) per workgroup
  uint32_t shared_bytes = 0;        // shared memory the kernel declares
};

// Tiles for fragments of `fragments`' shape (the policy's, real or emulated). Throws
// std::invalid_argument when the head dimension cannot fit the device's shared memory.
FlashTiling flash_tiling(const vk::DeviceCaps& caps, const vk::FragmentShape& fragments, uint32_t head_dim);

// Sets node.pipeline and node.groups for `queries` x `heads` (the push block is the
// attention family's, filled by the caller).
void set_flash_attention_kernel(const Graph& g, uint32_t head_dim, uint32_t mask, int64_t queries, int64_t heads,
                                DType kv_dtype, bool emulated, Node& node);

}  // namespace longstream::graph::ops
