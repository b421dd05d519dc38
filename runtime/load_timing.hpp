#pragma once
// The start-up timing of the CPU GEMM's two ways to load (shaders/load_probe.comp): on
// llvmpipe a buffer-address load is a run-time loop over the lanes whose cost depends on
// the CPU (a failed store-to-load forward each lane: ~22 cycles on AMD Zen 3, ~4 on the
// CPU the kernel was first tuned on), a texel fetch an unrolled gather. A CPU Device times
// both and the kernel policy's default CPU GEMM reads through texels where they were faster
// (gemm=regblock-texel; docs/performance.md, "Loads on llvmpipe").
#include <string>

namespace longstream::vk {

class Device;

struct LoadTiming {
  bool timed = false;         // false where not run (not a CPU device, no timestamps) or failed
  bool texel_faster = false;  // the texel fetches' best time under the address loads'
  double address_ms = 0, texel_ms = 0;
  std::string detail;  // one line: what ran, both times
};

// Each of 1024 lanes sums `words` floats of its own row, once with address loads, once with
// texel fetches; each dispatched once to warm up, then three times, the best time counting.
// Never throws: a failure is reported in `detail`.
LoadTiming time_texel_against_address_loads(const Device& device, bool int64, uint32_t words = 1024);

}  // namespace longstream::vk
