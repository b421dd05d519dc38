#pragma once
// The start-up self-test of the cooperative-matrix fragments (shaders/coopmat_selftest.comp):
// every primitive of shaders/include/coopmat_fragments.glsl on a few GEMM tiles (B row- and
// column-major from buffers, A through shared memory, scale, add, ReLU) and one attention
// case as attention_flash.comp uses them (S = Q K^T with K column-major from shared memory,
// S stored, rounded to f16 and reloaded as the A of P V), against a double-precision host
// reference of the same f16 inputs. A Device runs it for every usable shape of every
// extension it enabled; the kernel policy admits only the shapes that passed.
#include <optional>
#include <string>

#include "runtime/device_info.hpp"

namespace longstream::vk {

class Device;

struct FragmentSelfTest {
  bool passed = false;
  double max_error = 0;  // largest |device - reference| / (tolerance) over the cases; < 1 passes
  std::string detail;    // one clause: what ran and how it went
};

// The real fragments of `api` at `shape` (the device must have been created with the
// extension enabled) or, with no api, the emulation at `shape`. Never throws for a wrong
// result (that is `passed = false`); Vulkan errors (e.g. a pipeline the driver rejects)
// are reported as a failed test too.
FragmentSelfTest run_fragment_self_test(const Device& device, std::optional<FragmentApi> api, FragmentShape shape);
// The emulation at its shape (runtime/cooperative_matrix.hpp).
FragmentSelfTest run_emulated_fragment_self_test(const Device& device);

// Every usable shape of `api` through run_fragment_self_test: the state a Device records
// (`enabled` is the caller's).
FragmentApiState self_test_fragments(const Device& device, FragmentApi api);

}  // namespace longstream::vk
