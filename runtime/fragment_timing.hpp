#pragma once
// The start-up timing of the cooperative-matrix fragments: some drivers advertise the
// extensions without the hardware (llama.cpp met AMD and Intel ones), so a Device times one
// fragment GEMM against the shared-memory tiled GEMM (the GPU default without tensor cores)
// and the kernel policy uses the fragments only where they were faster.
#include <cstdint>
#include <optional>
#include <span>
#include <string>

#include "runtime/device_info.hpp"

namespace longstream::vk {

class Device;

struct FragmentTiming {
  bool timed = false;  // false where the device has no timestamps (or a pipeline failed): then faster stays true
  bool faster = true;  // the fragments' best time under the tiled kernel's
  double fragments_ms = 0, tiled_ms = 0;
  std::string detail;  // one line: what ran, both times
};

// One f16 x f16 GEMM of side `size` (x f32, W f16, y f32) on linear_coopmat with the real
// fragments of `api` (or, with no api, the emulation) at the tiles choose_coopmat_gemm_tiles
// picks among `shapes`, and on linear_tiled; each dispatched once to warm up, then three
// times, the best time counting. Never throws: a failure is reported in `detail`.
FragmentTiming time_fragments_against_tiled(const Device& device, std::optional<FragmentApi> api,
                                            std::span<const FragmentShape> shapes, uint32_t size = 1024);

}  // namespace longstream::vk
