#pragma once
// Cooperative matrices (tensor cores) as the kernels use them: the fragment shape a device
// offers for f16 x f16 -> f32 through VK_NV_cooperative_matrix, and the start-up self-test
// of the fragment primitives (shaders/include/coopmat_fragments.glsl, exercised by
// shaders/coopmat_selftest.comp) against a host reference. Every cooperative-matrix kernel
// family (GEMM, flash attention) is built on the same primitives, so one self-test vouches
// for all of them; the kernel policy admits the real variants only where it passed.
#include <cstdint>
#include <optional>
#include <string>

#include "runtime/device_info.hpp"

namespace longstream::vk {

class Device;

// One fragment multiply-accumulate: D (m x n, f32) += A (m x k, f16) * B (k x n, f16).
struct FragmentShape {
  uint32_t m = 16, n = 16, k = 16;
  bool operator==(const FragmentShape&) const = default;
};

// The shape the real fragments use on this device: the first (driver-preferred) NV shape
// with f16 A and B, f32 C and result at subgroup scope whose sides are multiples of 8 and at
// most 32 (16-byte aligned rows in shared memory, tiles that fit it), preferring 16x16x16; none without
// VK_NV_cooperative_matrix or such a shape.
std::optional<FragmentShape> usable_fragment_shape(const DeviceCaps& caps);

// The shape and subgroup size of the emulated fragments (any device with f16 storage).
FragmentShape emulated_fragment_shape();

// Whether the device's real fragments may be used: the extension and its features, a
// usable shape and the passed self-test. "" when they may; otherwise why not, as a clause
// after the device's name ("lacks VK_NV_cooperative_matrix ...").
std::string real_fragments_problem(const DeviceCaps& caps);

struct FragmentSelfTest {
  bool passed = false;
  double max_error = 0;  // largest |device - reference| / (tolerance) over the cases; < 1 passes
  std::string detail;    // one line: what ran and how it went
};

// Runs coopmat_selftest (a few tiles and k steps, B row- and column-major, scale, ReLU) on
// `device` with the real fragments (emulated = false: the device must have been created
// with the extension enabled) or the emulation, against a double-precision host reference
// of the same f16 inputs. Never throws for a wrong result (that is `passed = false`);
// Vulkan errors (e.g. a pipeline the driver rejects) are reported as a failed test too.
FragmentSelfTest run_fragment_self_test(const Device& device, bool emulated);

}  // namespace longstream::vk
