#pragma once
// Which kernel family every op uses on a device, decided once: the device's capabilities
// give the defaults (register-blocked GEMM and lanes attention on CPU Vulkan, shared-
// memory tiles on GPUs, subgroup reductions where the subgroup size can be pinned), and
// overrides from the environment and the command line replace them. The Device holds
// the resolved policy; every Graph copies it; tests set it directly.
//
// Overrides, by key (`--kernels key=value,...`) and environment variable: the table
// kKernelKeys below (README's table describes each row).
// gemm=coopmat (tensor cores) is allowed, and the default, only where the device lists a
// usable f16 shape of the extension coopmat names (khr: VK_KHR_cooperative_matrix, nv:
// VK_NV_cooperative_matrix; on: the device's preferred one, KHR where both pass) and passed
// the start-up fragment self-test (runtime/cooperative_matrix.hpp), with f16 on.
// gemm=coopmat-emulated is the same kernel on emulated fragments: any device with f16 and
// pinned subgroup shuffles, never a default (it is how the tensor-core kernels are tested
// on CPU Vulkan).
// An unknown key or value, or a kernel the device cannot run, is a KernelPolicyError.
#include <array>
#include <cstddef>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <tuple>
#include <type_traits>
#include <utility>
#include <vector>

#include "runtime/cooperative_matrix.hpp"
#include "runtime/device_info.hpp"

namespace longstream::vk {

// RegisterBlockedTexel: the register-blocked kernel reading x and W through texel buffers
// where a GEMM's shapes allow (others fall back to RegisterBlocked's loads).
enum class GemmKernel {
  RegisterBlocked,
  RegisterBlockedTexel,
  RegisterBlockedNoSubgroups,
  SharedTiled,
  CooperativeMatrix,
  CooperativeMatrixEmulated
};
// Flash: the fused cooperative-matrix kernel (attention_flash.comp) on tensor cores;
// FlashEmulated: the same kernel on the plain-GLSL fragment emulation (any device with f16
// storage and subgroup shuffles; slow, for tests and for checking a device's real variant).
enum class AttentionKernel { Simple, Lanes, Tiled, TiledNoSubgroups, Flash, FlashEmulated };
enum class NormKernel { Subgroup, Shared };
// Which extension's real fragments the tensor-core kernels use. On is an override only
// ("the device's preferred one"): a resolved or checked policy holds Off, Nv or Khr.
enum class CoopmatApi { Off, On, Nv, Khr };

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
  // The real tensor-core kernels may be used, on which extension (default: KHR where its
  // fragments passed the self-test, else NV where those did, else off).
  CoopmatApi cooperative_matrix = CoopmatApi::Off;
  // Streaming blocks append their keys and values to the cache in the QK-norm + RoPE kernel
  // instead of a separate ring_write pass (one dispatch and one read of k, v fewer). On
  // everywhere by default; off keeps the two-pass path testable.
  bool fuse_qkv = true;
  // A transformer block's LayerNorms are applied as the next GEMM loads x (a statistics pass
  // instead of the LayerNorm pass; graph/ops/layer_norm_linear.hpp). Default: GPUs, where
  // the GEMMs stage x through shared memory; off on CPU devices, where it did not pay
  // (docs/performance.md, "Fusions").
  bool fuse_ln = false;
  // Not a key: the device's real fragment shapes (those that passed the self-test) of the
  // extension in use where cooperative_matrix is on (set by resolve_kernel_policy and
  // check_kernel_policy), so ops need not ask the device.
  std::vector<FragmentShape> real_fragments;

  bool real_coopmat() const { return cooperative_matrix == CoopmatApi::Nv || cooperative_matrix == CoopmatApi::Khr; }
  // The fragments a cooperative-matrix kernel may be built on: the emulation's shape, or the
  // device's real ones, a kernel choosing among them per problem (runtime/fragment_choice.hpp;
  // std::logic_error where the policy has none).
  std::vector<FragmentShape> fragments(bool emulated) const;
  // The extension of the real fragments (std::logic_error where coopmat is off).
  FragmentApi fragment_api() const;

  // "gemm=regblock attention=lanes norm=subgroup subgroups=on f16=on int64=on coopmat=off fuse-qkv=on fuse-ln=off"
  std::string describe() const;
  // The same as (key, value) pairs, for JSON reports.
  std::vector<std::pair<std::string, std::string>> fields() const;
  bool operator==(const KernelPolicy&) const = default;
};

// ---- The keys ----------------------------------------------------------------------
// One row per key drives parsing (--kernels), the environment, merging overrides, the
// reports (fields(), describe()), the help text and the checks of the tests. Adding a key
// is one row in kKernelKeys, its member in KernelPolicy with its default in
// resolve_kernel_policy (and any refusal in its validation), and the kernel code.

template <class T>
struct KernelValue {
  const char* name;
  T value;
};

// How a key's variable is written: its value (LONGSTREAM_GEMM=tiled), or a kill switch
// (LONGSTREAM_NO_SUBGROUPS=1|true|yes|on sets the key to its value named "off";
// 0|false|no|off leaves it).
enum class KernelVariable { Value, KillSwitch };

template <class T>
struct KernelKey {
  const char* key;       // --kernels key
  const char* variable;  // its environment variable
  KernelVariable kind;
  std::span<const KernelValue<T>> values;  // what the key accepts, in help order
  T KernelPolicy::*member;
};

inline constexpr KernelValue<GemmKernel> kGemmKernels[] = {{"regblock", GemmKernel::RegisterBlocked},
                                                           {"regblock-texel", GemmKernel::RegisterBlockedTexel},
                                                           {"regblock-nosubgroups", GemmKernel::RegisterBlockedNoSubgroups},
                                                           {"tiled", GemmKernel::SharedTiled},
                                                           {"coopmat", GemmKernel::CooperativeMatrix},
                                                           {"coopmat-emulated", GemmKernel::CooperativeMatrixEmulated}};
inline constexpr KernelValue<AttentionKernel> kAttentionKernels[] = {{"simple", AttentionKernel::Simple},
                                                                     {"lanes", AttentionKernel::Lanes},
                                                                     {"tiled", AttentionKernel::Tiled},
                                                                     {"tiled-nosubgroups", AttentionKernel::TiledNoSubgroups},
                                                                     {"flash", AttentionKernel::Flash},
                                                                     {"flash-emulated", AttentionKernel::FlashEmulated}};
inline constexpr KernelValue<NormKernel> kNormKernels[] = {{"subgroup", NormKernel::Subgroup}, {"shared", NormKernel::Shared}};
inline constexpr KernelValue<bool> kSwitch[] = {{"on", true}, {"off", false}};
inline constexpr KernelValue<CoopmatApi> kCoopmatApis[] = {
    {"khr", CoopmatApi::Khr}, {"nv", CoopmatApi::Nv}, {"on", CoopmatApi::On}, {"off", CoopmatApi::Off}};

// In report order (describe(), fields(), the help text, the `devices --json` choices).
inline constexpr std::tuple kKernelKeys{
    KernelKey<GemmKernel>{"gemm", "LONGSTREAM_GEMM", KernelVariable::Value, kGemmKernels, &KernelPolicy::gemm},
    KernelKey<AttentionKernel>{"attention", "LONGSTREAM_ATTENTION", KernelVariable::Value, kAttentionKernels,
                               &KernelPolicy::attention},
    KernelKey<NormKernel>{"norm", "LONGSTREAM_NORM", KernelVariable::Value, kNormKernels, &KernelPolicy::norm},
    KernelKey<bool>{"subgroups", "LONGSTREAM_NO_SUBGROUPS", KernelVariable::KillSwitch, kSwitch, &KernelPolicy::subgroups},
    KernelKey<bool>{"f16", "LONGSTREAM_FORCE_FP32", KernelVariable::KillSwitch, kSwitch, &KernelPolicy::fp16},
    KernelKey<bool>{"int64", "LONGSTREAM_NO_INT64", KernelVariable::KillSwitch, kSwitch, &KernelPolicy::int64},
    KernelKey<CoopmatApi>{"coopmat", "LONGSTREAM_NO_COOPMAT", KernelVariable::KillSwitch, kCoopmatApis,
                          &KernelPolicy::cooperative_matrix},
    KernelKey<bool>{"fuse-qkv", "LONGSTREAM_NO_FUSE_QKV", KernelVariable::KillSwitch, kSwitch, &KernelPolicy::fuse_qkv},
    KernelKey<bool>{"fuse-ln", "LONGSTREAM_FUSE_LN", KernelVariable::Value, kSwitch, &KernelPolicy::fuse_ln},
};
inline constexpr size_t kKernelKeyCount = std::tuple_size_v<decltype(kKernelKeys)>;

// Calls f(row, index) for every row, in order.
template <class F>
void for_each_kernel_key(F&& f) {
  [&]<size_t... I>(std::index_sequence<I...>) { (f(std::get<I>(kKernelKeys), I), ...); }(
      std::make_index_sequence<kKernelKeyCount>{});
}

// Some keys set (the rest keep the device's defaults), with where each came from.
class KernelOverrides {
 public:
  // The value a key's member is overridden with, if that key is set.
  template <class T>
  std::optional<T> get(T KernelPolicy::*member) const {
    std::optional<T> out;
    for_each_kernel_key([&](const auto& row, size_t i) {
      if constexpr (std::is_same_v<decltype(row.member), T KernelPolicy::*>)
        if (row.member == member && set_[i]) out = values_.*member;
    });
    return out;
  }
  // Sets the key whose row names `member`.
  template <class T>
  void set(T KernelPolicy::*member, T value) {
    for_each_kernel_key([&](const auto& row, size_t i) {
      if constexpr (std::is_same_v<decltype(row.member), T KernelPolicy::*>)
        if (row.member == member) set_[i] = true;
    });
    values_.*member = value;
  }
  bool empty() const;
  // Every key set here replaces that member of `policy`.
  void apply_to(KernelPolicy& policy) const;
  // Later overrides win: environment.then(command_line).
  KernelOverrides then(const KernelOverrides& later) const;

  std::vector<std::string> sources;  // where each override came from, for messages

 private:
  KernelPolicy values_;
  std::array<bool, kKernelKeyCount> set_{};
};

class KernelPolicyError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// "gemm=tiled,attention=lanes" (the --kernels value); `source` names it in errors.
KernelOverrides parse_kernel_overrides(const std::string& text, const std::string& source = "--kernels");
// Every row's variable that is set and not empty.
KernelOverrides environment_kernel_overrides();

// The device's best policy with the overrides applied; throws KernelPolicyError naming
// the override when the device cannot run what it asks for.
KernelPolicy resolve_kernel_policy(const DeviceCaps& caps, const KernelOverrides& overrides = {});
// Throws KernelPolicyError when the device cannot run `policy` (for policies set directly);
// returns it with the device's fragment shape filled in.
KernelPolicy check_kernel_policy(const DeviceCaps& caps, const KernelPolicy& policy);
// Whether a device should enable, and self-test, its real cooperative-matrix fragments of
// `api`: this build and the device have them, and the overrides switch neither f16 off nor
// coopmat off or to the other extension.
bool real_fragments_wanted(const DeviceCaps& caps, const KernelOverrides& overrides, FragmentApi api);

// What the keys accept, for help texts.
std::string kernel_override_help();
// Every key with the values it accepts, in the order of kernel_override_help().
std::vector<std::pair<std::string, std::vector<std::string>>> kernel_override_values();

}  // namespace longstream::vk
