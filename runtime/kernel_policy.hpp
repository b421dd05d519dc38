#pragma once
// Which kernel family every op uses on a device, decided once: the device's capabilities
// give the defaults (register-blocked GEMM and lanes attention on CPU Vulkan, shared-
// memory tiles on GPUs, subgroup reductions where the subgroup size can be pinned), and
// overrides from the environment and the command line replace them. The Device holds
// the resolved policy; every Graph copies it; tests set it directly.
//
// Overrides, by key (`--kernels key=value,...`) and environment variable:
//   gemm       LONGSTREAM_GEMM         regblock | regblock-nosubgroups | tiled | coopmat | coopmat-emulated
//   attention  LONGSTREAM_ATTENTION    simple | lanes | tiled | tiled-nosubgroups | flash | flash-emulated
//   norm       LONGSTREAM_NORM         subgroup | shared
//   subgroups  LONGSTREAM_NO_SUBGROUPS on | off   (the variable is a flag: 1 = off)
//   f16        LONGSTREAM_FORCE_FP32   on | off   (f16 storage for weights / K/V; 1 = off)
//   int64      LONGSTREAM_NO_INT64     on | off   (64-bit integer loads in the CPU kernels; 1 = off)
//   coopmat    LONGSTREAM_NO_COOPMAT   on | off   (the real cooperative-matrix kernels; 1 = off)
//   fuse-qkv   LONGSTREAM_NO_FUSE_QKV  on | off   (QK-norm + RoPE + K/V cache append in one kernel; 1 = off)
//   fuse-ln    LONGSTREAM_FUSE_LN      on | off   (LayerNorm fused into the next GEMM's x loads)
// gemm=coopmat (tensor cores, VK_NV_cooperative_matrix) is allowed, and the default, only
// where the device lists a usable f16 shape and passed the start-up fragment self-test
// (runtime/cooperative_matrix.hpp), with coopmat and f16 on. gemm=coopmat-emulated is the
// same kernel on emulated fragments: any device with f16 and pinned subgroup shuffles,
// never a default (it is how the tensor-core kernels are tested on CPU Vulkan).
// An unknown key or value, or a kernel the device cannot run, is a KernelPolicyError.
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "runtime/device_info.hpp"

namespace longstream::vk {

enum class GemmKernel { RegisterBlocked, RegisterBlockedNoSubgroups, SharedTiled, CooperativeMatrix, CooperativeMatrixEmulated };
// Flash: the fused cooperative-matrix kernel (attention_flash.comp) on tensor cores;
// FlashEmulated: the same kernel on the plain-GLSL fragment emulation (any device with f16
// storage and subgroup shuffles; slow, for tests and for checking a device's real variant).
enum class AttentionKernel { Simple, Lanes, Tiled, TiledNoSubgroups, Flash, FlashEmulated };
enum class NormKernel { Subgroup, Shared };

struct KernelPolicy {
  GemmKernel gemm = GemmKernel::SharedTiled;
  AttentionKernel attention = AttentionKernel::Simple;
  NormKernel norm = NormKernel::Shared;
  bool subgroups = false;           // subgroup operations in any kernel
  bool fp16 = false;                // f16 storage (weights, K/V caches) may be used
  // 64-bit integer loads (uint64_t, the Int64 capability) in linear_regblock and
  // attention_lanes; off selects their noint64 variants (uvec2 loads). Addresses never
  // need it (they are uvec2 in every kernel). Default: the device's shaderInt64.
  bool int64 = false;
  bool cooperative_matrix = false;  // the real tensor-core kernels may be used (default: where they passed the self-test)
  // Streaming blocks append their keys and values to the cache in the QK-norm + RoPE kernel
  // instead of a separate ring_write pass (one dispatch and one read of k, v fewer). On
  // everywhere by default; off keeps the two-pass path testable.
  bool fuse_qkv = true;
  // A transformer block's LayerNorms are applied as the next GEMM loads x (a statistics pass
  // instead of the LayerNorm pass; graph/ops/layer_norm_linear.hpp). Default: GPUs, where
  // the GEMMs stage x through shared memory; off on CPU devices, where it did not pay
  // (docs/performance.md, "Fusions").
  bool fuse_ln = false;

  // "gemm=regblock attention=lanes norm=subgroup subgroups=on f16=on int64=on coopmat=off fuse-qkv=on fuse-ln=off"
  std::string describe() const;
  // The same as (key, value) pairs, for JSON reports.
  std::vector<std::pair<std::string, std::string>> fields() const;
  bool operator==(const KernelPolicy&) const = default;
};

struct KernelOverrides {
  std::optional<GemmKernel> gemm;
  std::optional<AttentionKernel> attention;
  std::optional<NormKernel> norm;
  std::optional<bool> subgroups, fp16, int64, cooperative_matrix, fuse_qkv, fuse_ln;
  std::vector<std::string> sources;  // where each override came from, for messages

  // Later overrides win: environment.then(command_line).
  KernelOverrides then(const KernelOverrides& later) const;
};

class KernelPolicyError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// "gemm=tiled,attention=lanes" (the --kernels value); `source` names it in errors.
KernelOverrides parse_kernel_overrides(const std::string& text, const std::string& source = "--kernels");
// LONGSTREAM_GEMM, LONGSTREAM_ATTENTION, LONGSTREAM_NORM, LONGSTREAM_NO_SUBGROUPS,
// LONGSTREAM_FORCE_FP32, LONGSTREAM_NO_INT64, LONGSTREAM_NO_COOPMAT, LONGSTREAM_NO_FUSE_QKV, LONGSTREAM_FUSE_LN.
KernelOverrides environment_kernel_overrides();

// The device's best policy with the overrides applied; throws KernelPolicyError naming
// the override when the device cannot run what it asks for.
KernelPolicy resolve_kernel_policy(const DeviceCaps& caps, const KernelOverrides& overrides = {});
// Throws KernelPolicyError when the device cannot run `policy` (for policies set directly).
void check_kernel_policy(const DeviceCaps& caps, const KernelPolicy& policy);

// What the keys accept, for help texts.
std::string kernel_override_help();
// Every key with the values it accepts, in the order of kernel_override_help().
std::vector<std::pair<std::string, std::vector<std::string>>> kernel_override_values();

}  // namespace longstream::vk
