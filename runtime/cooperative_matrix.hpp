#pragma once
// Cooperative matrices (tensor cores) as the kernels use them: the fragment shapes a device
// offers for f16 x f16 -> f32 through VK_KHR_cooperative_matrix or VK_NV_cooperative_matrix,
// and the start-up self-test of the fragment primitives (shaders/include/coopmat_fragments.glsl,
// exercised by shaders/coopmat_selftest.comp: runtime/fragment_self_test.hpp) against a host
// reference, per extension and per shape. Every cooperative-matrix kernel family (GEMM, flash attention) is built on the
// same primitives, so one self-test vouches for all of them; the kernel policy admits the
// real variants only where it passed, and only the shapes that passed.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "runtime/device_info.hpp"

namespace longstream::vk {

// The shapes the real fragments of `api` may use on this device, in driver order: f16 A
// and B, f32 C and result at subgroup scope, sides multiples of 8 and at most 32 (16-byte
// aligned rows in shared memory, tiles that fit it); none without the extension. Which one
// a kernel uses is chosen per problem (runtime/fragment_choice.hpp).
std::vector<FragmentShape> usable_fragment_shapes(const DeviceCaps& caps, FragmentApi api);

// Whether this build has the KHR variants of the kernels (a glslang >= 13 was configured:
// cmake/KhrShaderCompiler.cmake).
bool khr_kernels_built();

// The shape of the emulated fragments (any device with f16 storage).
FragmentShape emulated_fragment_shape();

// Whether the device's real fragments of `api` may be used: this build has its modules,
// the extension and its features, a usable shape, the passed self-test, and the start-up
// timing found them faster than the tiled GEMM. "" when they may; otherwise why not, as a
// clause after the device's name ("lacks VK_NV_cooperative_matrix ...").
std::string real_fragments_problem(const DeviceCaps& caps, FragmentApi api);
// The same for the extension the default policy would use: "" where either may be used,
// else the reason of KHR where the device offers it (or NV does not), else NV's.
std::string real_fragments_problem(const DeviceCaps& caps);
// The extension the default policy uses: KHR where both may be used (the one AMD, Intel and
// NVIDIA share; the device check compares them on NVIDIA), else the one that may; none
// where neither may.
std::optional<FragmentApi> preferred_fragment_api(const DeviceCaps& caps);

}  // namespace longstream::vk
