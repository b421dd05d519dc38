#include "runtime/kernel_policy.hpp"

#include <array>
#include <cstdlib>

#include "runtime/cooperative_matrix.hpp"

namespace longstream::vk {
namespace {

// Kill-switch variables: true means "switch the feature off".
constexpr KernelValue<bool> kFlag[] = {{"1", true},  {"true", true},   {"yes", true}, {"on", true},
                                       {"0", false}, {"false", false}, {"no", false}, {"off", false}};

template <class T>
std::string allowed(std::span<const KernelValue<T>> values) {
  std::string s;
  for (const auto& e : values) s += (s.empty() ? "" : ", ") + std::string(e.name);
  return s;
}

template <class T>
T lookup(std::span<const KernelValue<T>> values, const std::string& value, const std::string& source) {
  for (const auto& e : values)
    if (value == e.name) return e.value;
  throw KernelPolicyError(source + ": unknown value '" + value + "' (allowed: " + allowed(values) + ")");
}

template <class T>
const char* name_of(std::span<const KernelValue<T>> values, T value) {
  for (const auto& e : values)
    if (e.value == value) return e.name;
  return "?";
}

std::string key_list() {
  std::string s;
  for_each_kernel_key([&](const auto& row, size_t) { s += (s.empty() ? "" : ", ") + std::string(row.key); });
  return s;
}

bool subgroups_possible(const DeviceCaps& c) {
  return c.subgroup_in_compute && (c.subgroup_ops & VK_SUBGROUP_FEATURE_ARITHMETIC_BIT);
}
bool fp16_possible(const DeviceCaps& c) { return c.shader_float16 && c.storage_buffer_16bit; }
bool int64_possible(const DeviceCaps& c) { return c.shader_int64; }
bool shuffles(const DeviceCaps& c, const KernelPolicy& p) {
  return p.subgroups && (c.subgroup_ops & VK_SUBGROUP_FEATURE_SHUFFLE_BIT);
}
// Kernels that share values across a subgroup assume one size per pipeline.
bool fixed_subgroup_size(const DeviceCaps& c) {
  return c.subgroup_size_control || c.min_subgroup_size == c.max_subgroup_size;
}

// The emulated cooperative-matrix fragments: subgroup shuffles at one pinned size (CM_SG) and
// f16 arithmetic.
std::string emulated_fragments_problem(const DeviceCaps& c, const KernelPolicy& p) {
  if (!p.fp16) return "needs f16 (shaderFloat16 and 16-bit storage, not switched off by f16=off)";
  if (!shuffles(c, p) || !fixed_subgroup_size(c)) return "needs subgroup shuffles at a fixed subgroup size";
  if (c.subgroup_size < 4 || c.subgroup_size > 64) return "needs a subgroup size from 4 to 64";
  return "";
}
// Why gemm=coopmat cannot be used ("" when it can), as a whole clause: the policy's switches
// and the device's real fragments of the extension it names (runtime/cooperative_matrix.hpp).
std::string coopmat_refusal(const DeviceCaps& c, const KernelPolicy& p) {
  const std::string e = p.real_coopmat() ? real_fragments_problem(c, p.fragment_api()) : real_fragments_problem(c);
  if (!e.empty()) return c.name + " " + e;
  if (!p.fp16) return "f16 is switched off (f16=off or LONGSTREAM_FORCE_FP32)";
  if (!p.real_coopmat()) return "cooperative matrices are switched off (coopmat=off or LONGSTREAM_NO_COOPMAT)";
  return "";
}

// Why the device cannot run this choice ("" when it can).
std::string gemm_problem(const DeviceCaps& c, const KernelPolicy& p) {
  if (p.gemm == GemmKernel::CooperativeMatrixEmulated) return emulated_fragments_problem(c, p);
  if (p.gemm != GemmKernel::RegisterBlocked && p.gemm != GemmKernel::RegisterBlockedTexel) return "";
  const uint32_t n = c.subgroup_size;
  if (!shuffles(c, p) || !fixed_subgroup_size(c)) return "needs subgroup shuffles at a fixed subgroup size";
  if (n < 2 || n > 64 || (n & (n - 1))) return "needs a power-of-two subgroup size from 2 to 64";
  return "";
}
std::string attention_problem(const DeviceCaps& c, const KernelPolicy& p) {
  if (p.attention == AttentionKernel::Lanes && (!shuffles(c, p) || !fixed_subgroup_size(c)))
    return "needs subgroup shuffles at a fixed subgroup size";
  if (p.attention == AttentionKernel::Tiled && !shuffles(c, p)) return "needs subgroup shuffles";
  // Flash runs on the same fragments as the cooperative-matrix GEMM: the emulation's needs
  // for both variants, and for the real one also coopmat_refusal (checked by the callers).
  if (p.attention == AttentionKernel::Flash || p.attention == AttentionKernel::FlashEmulated)
    return emulated_fragments_problem(c, p);
  return "";
}
std::string norm_problem(const DeviceCaps& c, const KernelPolicy& p) {
  if (p.norm != NormKernel::Subgroup) return "";
  if (!p.subgroups || !c.subgroup_size_control || c.subgroup_size < 4 || c.subgroup_size > 128)
    return "needs subgroup arithmetic with a pinned subgroup size from 4 to 128";
  return "";
}

[[noreturn]] void refuse(const DeviceCaps& c, const std::string& what, const std::string& problem) {
  throw KernelPolicyError(what + ": " + problem + ", which " + c.name + " does not offer");
}

std::string source_of(const KernelOverrides& o) {
  std::string s;
  for (const auto& x : o.sources) s += (s.empty() ? "" : ", ") + x;
  return s.empty() ? "kernel policy" : s;
}

// The one validation: throws naming the setting the device cannot run. `source` names the
// overrides that resolved `p` (messages "<source> (gemm=tiled): ..."); empty for a policy
// set directly ("gemm=tiled: ...").
KernelPolicy validated(const DeviceCaps& c, KernelPolicy p, const std::string& source) {
  auto label = [&](const std::string& what) { return source.empty() ? what : source + " (" + what + ")"; };
  auto refuse_switch = [&](const std::string& what, const std::string& problem) {
    if (source.empty()) refuse(c, what, problem);
    refuse(c, source, what + " " + problem);
  };
  if (p.subgroups && !subgroups_possible(c)) refuse_switch("subgroups=on", "needs subgroup arithmetic in compute shaders");
  if (p.fp16 && !fp16_possible(c)) refuse_switch("f16=on", "needs shaderFloat16 and 16-bit storage buffers");
  if (p.int64 && !int64_possible(c)) refuse_switch("int64=on", "needs shaderInt64");
  if (p.cooperative_matrix == CoopmatApi::On) {
    const std::optional<FragmentApi> api = preferred_fragment_api(c);
    if (!api) throw KernelPolicyError(label("coopmat=on") + ": " + c.name + " " + real_fragments_problem(c));
    p.cooperative_matrix = *api == FragmentApi::Khr ? CoopmatApi::Khr : CoopmatApi::Nv;
  }
  if (p.real_coopmat()) {
    const std::string what = std::string("coopmat=") + name_of<CoopmatApi>(kCoopmatApis, p.cooperative_matrix);
    if (const std::string e = real_fragments_problem(c, p.fragment_api()); !e.empty())
      throw KernelPolicyError(label(what) + ": " + c.name + " " + e);
    if (!p.fp16) throw KernelPolicyError(label(what) + ": needs f16, which f16=off switches off");
  }
  if (p.gemm == GemmKernel::CooperativeMatrix)
    if (const std::string e = coopmat_refusal(c, p); !e.empty()) throw KernelPolicyError(label("gemm=coopmat") + ": " + e);
  if (p.attention == AttentionKernel::Flash)
    if (const std::string e = coopmat_refusal(c, p); !e.empty()) throw KernelPolicyError(label("attention=flash") + ": " + e);
  if (auto e = gemm_problem(c, p); !e.empty()) refuse(c, label(std::string("gemm=") + name_of<GemmKernel>(kGemmKernels, p.gemm)), e);
  if (auto e = attention_problem(c, p); !e.empty())
    refuse(c, label(std::string("attention=") + name_of<AttentionKernel>(kAttentionKernels, p.attention)), e);
  if (auto e = norm_problem(c, p); !e.empty()) refuse(c, label(std::string("norm=") + name_of<NormKernel>(kNormKernels, p.norm)), e);
  p.real_fragments = p.real_coopmat() ? c.fragments(p.fragment_api()).passed : std::vector<FragmentShape>{};
  return p;
}

}  // namespace

std::vector<FragmentShape> KernelPolicy::fragments(bool emulated) const {
  if (emulated) return {emulated_fragment_shape()};
  if (real_fragments.empty())
    throw std::logic_error("a real cooperative-matrix kernel under a policy without the device's fragments");
  return real_fragments;
}

FragmentApi KernelPolicy::fragment_api() const {
  if (!real_coopmat()) throw std::logic_error("a real cooperative-matrix kernel under a policy with coopmat off");
  return cooperative_matrix == CoopmatApi::Khr ? FragmentApi::Khr : FragmentApi::Nv;
}

std::vector<std::pair<std::string, std::string>> KernelPolicy::fields() const {
  std::vector<std::pair<std::string, std::string>> out;
  for_each_kernel_key([&](const auto& row, size_t) { out.emplace_back(row.key, name_of(row.values, this->*row.member)); });
  return out;
}

std::string KernelPolicy::describe() const {
  std::string s;
  for (const auto& [k, v] : fields()) s += (s.empty() ? "" : " ") + k + "=" + v;
  return s;
}

bool KernelOverrides::empty() const {
  for (bool b : set_)
    if (b) return false;
  return true;
}

void KernelOverrides::apply_to(KernelPolicy& policy) const {
  for_each_kernel_key([&](const auto& row, size_t i) {
    if (set_[i]) policy.*row.member = values_.*row.member;
  });
}

KernelOverrides KernelOverrides::then(const KernelOverrides& later) const {
  KernelOverrides o = *this;
  later.apply_to(o.values_);
  for (size_t i = 0; i < kKernelKeyCount; ++i) o.set_[i] = o.set_[i] || later.set_[i];
  o.sources.insert(o.sources.end(), later.sources.begin(), later.sources.end());
  return o;
}

KernelOverrides parse_kernel_overrides(const std::string& text, const std::string& source) {
  KernelOverrides o;
  size_t at = 0;
  while (at <= text.size() && !text.empty()) {
    const size_t end = std::min(text.find(',', at), text.size());
    const std::string item = text.substr(at, end - at);
    const size_t eq = item.find('=');
    if (eq == std::string::npos) throw KernelPolicyError(source + ": '" + item + "' is not key=value (keys: " + key_list() + ")");
    const std::string key = item.substr(0, eq), value = item.substr(eq + 1);
    bool known = false;
    for_each_kernel_key([&](const auto& row, size_t) {
      if (key != row.key) return;
      known = true;
      o.set(row.member, lookup(row.values, value, source + " " + key));
    });
    if (!known) throw KernelPolicyError(source + ": unknown key '" + key + "' (keys: " + key_list() + ")");
    at = end + 1;
  }
  if (!text.empty()) o.sources.push_back(source + " " + text);
  return o;
}

KernelOverrides environment_kernel_overrides() {
  KernelOverrides o;
  for_each_kernel_key([&](const auto& row, size_t) {
    const char* v = std::getenv(row.variable);
    if (!v || !*v) return;
    o.sources.push_back(std::string(row.variable) + "=" + v);
    if (row.kind == KernelVariable::Value) {
      o.set(row.member, lookup(row.values, v, row.variable));
    } else if (lookup<bool>(kFlag, v, row.variable)) {
      o.set(row.member, lookup(row.values, "off", row.variable));
    }
  });
  return o;
}

KernelPolicy resolve_kernel_policy(const DeviceCaps& c, const KernelOverrides& o) {
  // Defaults: the fastest family the device can run (never the emulated fragments), given
  // the switches as overridden; then every override replaces its default.
  KernelPolicy p;
  p.subgroups = o.get(&KernelPolicy::subgroups).value_or(subgroups_possible(c));
  p.fp16 = o.get(&KernelPolicy::fp16).value_or(fp16_possible(c));
  p.int64 = o.get(&KernelPolicy::int64).value_or(int64_possible(c));
  // Tensor cores where the device has usable shapes and passed the start-up self-test, on
  // KHR where both extensions did (switched on where it cannot, validated() refuses it
  // before any family).
  const std::optional<FragmentApi> preferred = p.fp16 ? preferred_fragment_api(c) : std::nullopt;
  p.cooperative_matrix = o.get(&KernelPolicy::cooperative_matrix)
                             .value_or(!preferred                       ? CoopmatApi::Off
                                       : *preferred == FragmentApi::Khr ? CoopmatApi::Khr
                                                                        : CoopmatApi::Nv);
  const bool tensor_cores = p.cooperative_matrix != CoopmatApi::Off;
  const bool cpu = c.type == VK_PHYSICAL_DEVICE_TYPE_CPU;
  // On a CPU device texel fetches where the start-up timing found them faster (runtime/load_timing.hpp).
  const GemmKernel cpu_gemm = c.texel_loads_faster ? GemmKernel::RegisterBlockedTexel : GemmKernel::RegisterBlocked;
  p.gemm = tensor_cores ? GemmKernel::CooperativeMatrix : cpu ? cpu_gemm : GemmKernel::SharedTiled;
  if ((p.gemm == GemmKernel::RegisterBlocked || p.gemm == GemmKernel::RegisterBlockedTexel) && !gemm_problem(c, p).empty())
    p.gemm = GemmKernel::RegisterBlockedNoSubgroups;
  p.attention = cpu ? AttentionKernel::Lanes : tensor_cores ? AttentionKernel::Flash : AttentionKernel::Tiled;
  if (p.attention == AttentionKernel::Flash && !attention_problem(c, p).empty()) p.attention = AttentionKernel::Tiled;
  if (!attention_problem(c, p).empty())
    p.attention = p.attention == AttentionKernel::Lanes ? AttentionKernel::Simple : AttentionKernel::TiledNoSubgroups;
  p.norm = NormKernel::Subgroup;
  if (!norm_problem(c, p).empty()) p.norm = NormKernel::Shared;
  p.fuse_qkv = true;  // any device: the fused kernel needs nothing the separate ones do not
  p.fuse_ln = !cpu;   // did not pay on lavapipe (docs/performance.md)
  o.apply_to(p);
  return validated(c, p, source_of(o));
}

KernelPolicy check_kernel_policy(const DeviceCaps& c, const KernelPolicy& p) { return validated(c, p, ""); }

bool real_fragments_wanted(const DeviceCaps& c, const KernelOverrides& o, FragmentApi api) {
  DeviceCaps tested = c;  // as if the self-test (and timing) the answer leads to had passed
  tested.fragments(api).self_test = FragmentSelfTestState::Passed;
  tested.fragments(api).faster_than_tiled = true;
  const CoopmatApi choice = o.get(&KernelPolicy::cooperative_matrix).value_or(CoopmatApi::On);
  const bool named = choice == CoopmatApi::On || choice == (api == FragmentApi::Khr ? CoopmatApi::Khr : CoopmatApi::Nv);
  return named && o.get(&KernelPolicy::fp16).value_or(true) && real_fragments_problem(tested, api).empty();
}

std::vector<std::pair<std::string, std::vector<std::string>>> kernel_override_values() {
  std::vector<std::pair<std::string, std::vector<std::string>>> out;
  for_each_kernel_key([&](const auto& row, size_t) {
    std::vector<std::string> names;
    for (const auto& e : row.values) names.push_back(e.name);
    out.emplace_back(row.key, std::move(names));
  });
  return out;
}

// "gemm=...; attention=...; norm=...; subgroups, f16, ...=on|off": the on/off switches last, together.
std::string kernel_override_help() {
  std::string families, switches;
  for_each_kernel_key([&](const auto& row, size_t) {
    if constexpr (std::is_same_v<decltype(row.member), bool KernelPolicy::*>)
      switches += (switches.empty() ? "" : ", ") + std::string(row.key);
    else
      families += (families.empty() ? "" : "; ") + std::string(row.key) + "=" + allowed(row.values);
  });
  return families + "; " + switches + "=on|off";
}

}  // namespace longstream::vk
