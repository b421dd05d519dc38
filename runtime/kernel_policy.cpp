#include "runtime/kernel_policy.hpp"

#include <array>
#include <cstdlib>

#include "runtime/cooperative_matrix.hpp"

namespace longstream::vk {
namespace {

template <class E>
struct Named {
  const char* name;
  E value;
};

constexpr std::array<Named<GemmKernel>, 5> kGemm{{{"regblock", GemmKernel::RegisterBlocked},
                                                  {"regblock-nosubgroups", GemmKernel::RegisterBlockedNoSubgroups},
                                                  {"tiled", GemmKernel::SharedTiled},
                                                  {"coopmat", GemmKernel::CooperativeMatrix},
                                                  {"coopmat-emulated", GemmKernel::CooperativeMatrixEmulated}}};
constexpr std::array<Named<AttentionKernel>, 6> kAttention{{{"simple", AttentionKernel::Simple},
                                                            {"lanes", AttentionKernel::Lanes},
                                                            {"tiled", AttentionKernel::Tiled},
                                                            {"tiled-nosubgroups", AttentionKernel::TiledNoSubgroups},
                                                            {"flash", AttentionKernel::Flash},
                                                            {"flash-emulated", AttentionKernel::FlashEmulated}}};
constexpr std::array<Named<NormKernel>, 2> kNorm{{{"subgroup", NormKernel::Subgroup}, {"shared", NormKernel::Shared}}};
constexpr std::array<Named<bool>, 2> kSwitch{{{"on", true}, {"off", false}}};
// Environment kill-switches: true means "switch the feature off".
constexpr std::array<Named<bool>, 8> kFlag{{{"1", true}, {"true", true}, {"yes", true}, {"on", true},
                                            {"0", false}, {"false", false}, {"no", false}, {"off", false}}};

template <class E, size_t N>
std::string allowed(const std::array<Named<E>, N>& table) {
  std::string s;
  for (const auto& e : table) s += (s.empty() ? "" : ", ") + std::string(e.name);
  return s;
}

template <class E, size_t N>
E lookup(const std::array<Named<E>, N>& table, const std::string& value, const std::string& source) {
  for (const auto& e : table)
    if (value == e.name) return e.value;
  throw KernelPolicyError(source + ": unknown value '" + value + "' (allowed: " + allowed(table) + ")");
}

template <class E, size_t N>
const char* name_of(const std::array<Named<E>, N>& table, E value) {
  for (const auto& e : table)
    if (e.value == value) return e.name;
  return "?";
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
// and the device's real fragments (runtime/cooperative_matrix.hpp).
std::string coopmat_refusal(const DeviceCaps& c, const KernelPolicy& p) {
  if (const std::string e = real_fragments_problem(c); !e.empty()) return c.name + " " + e;
  if (!p.fp16) return "f16 is switched off (f16=off or LONGSTREAM_FORCE_FP32)";
  if (!p.cooperative_matrix) return "cooperative matrices are switched off (coopmat=off or LONGSTREAM_NO_COOPMAT)";
  return "";
}

// Why the device cannot run this choice ("" when it can).
std::string gemm_problem(const DeviceCaps& c, const KernelPolicy& p) {
  if (p.gemm == GemmKernel::CooperativeMatrixEmulated) return emulated_fragments_problem(c, p);
  if (p.gemm != GemmKernel::RegisterBlocked) return "";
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

}  // namespace

std::vector<std::pair<std::string, std::string>> KernelPolicy::fields() const {
  return {{"gemm", name_of(kGemm, gemm)},
          {"attention", name_of(kAttention, attention)},
          {"norm", name_of(kNorm, norm)},
          {"subgroups", subgroups ? "on" : "off"},
          {"f16", fp16 ? "on" : "off"},
          {"int64", int64 ? "on" : "off"},
          {"coopmat", cooperative_matrix ? "on" : "off"},
          {"fuse-qkv", fuse_qkv ? "on" : "off"},
          {"fuse-ln", fuse_ln ? "on" : "off"}};
}

std::string KernelPolicy::describe() const {
  std::string s;
  for (const auto& [k, v] : fields()) s += (s.empty() ? "" : " ") + k + "=" + v;
  return s;
}

KernelOverrides KernelOverrides::then(const KernelOverrides& later) const {
  KernelOverrides o = *this;
  if (later.gemm) o.gemm = later.gemm;
  if (later.attention) o.attention = later.attention;
  if (later.norm) o.norm = later.norm;
  if (later.subgroups) o.subgroups = later.subgroups;
  if (later.fp16) o.fp16 = later.fp16;
  if (later.int64) o.int64 = later.int64;
  if (later.cooperative_matrix) o.cooperative_matrix = later.cooperative_matrix;
  if (later.fuse_qkv) o.fuse_qkv = later.fuse_qkv;
  if (later.fuse_ln) o.fuse_ln = later.fuse_ln;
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
    if (eq == std::string::npos)
      throw KernelPolicyError(source + ": '" + item + "' is not key=value (keys: gemm, attention, norm, subgroups, f16, int64, coopmat, fuse-qkv, fuse-ln)");
    const std::string key = item.substr(0, eq), value = item.substr(eq + 1);
    const std::string where = source + " " + key;
    if (key == "gemm") o.gemm = lookup(kGemm, value, where);
    else if (key == "attention") o.attention = lookup(kAttention, value, where);
    else if (key == "norm") o.norm = lookup(kNorm, value, where);
    else if (key == "subgroups") o.subgroups = lookup(kSwitch, value, where);
    else if (key == "f16") o.fp16 = lookup(kSwitch, value, where);
    else if (key == "int64") o.int64 = lookup(kSwitch, value, where);
    else if (key == "coopmat") o.cooperative_matrix = lookup(kSwitch, value, where);
    else if (key == "fuse-qkv") o.fuse_qkv = lookup(kSwitch, value, where);
    else if (key == "fuse-ln") o.fuse_ln = lookup(kSwitch, value, where);
    else throw KernelPolicyError(source + ": unknown key '" + key + "' (keys: gemm, attention, norm, subgroups, f16, int64, coopmat, fuse-qkv, fuse-ln)");
    at = end + 1;
  }
  if (!text.empty()) o.sources.push_back(source + " " + text);
  return o;
}

KernelOverrides environment_kernel_overrides() {
  KernelOverrides o;
  auto env = [&](const char* name) -> const char* {
    const char* v = std::getenv(name);
    if (v && *v) o.sources.push_back(std::string(name) + "=" + v);
    return v && *v ? v : nullptr;
  };
  if (const char* v = env("LONGSTREAM_GEMM")) o.gemm = lookup(kGemm, v, "LONGSTREAM_GEMM");
  if (const char* v = env("LONGSTREAM_ATTENTION")) o.attention = lookup(kAttention, v, "LONGSTREAM_ATTENTION");
  if (const char* v = env("LONGSTREAM_NORM")) o.norm = lookup(kNorm, v, "LONGSTREAM_NORM");
  if (const char* v = env("LONGSTREAM_NO_SUBGROUPS"); v && lookup(kFlag, v, "LONGSTREAM_NO_SUBGROUPS")) o.subgroups = false;
  if (const char* v = env("LONGSTREAM_FORCE_FP32"); v && lookup(kFlag, v, "LONGSTREAM_FORCE_FP32")) o.fp16 = false;
  if (const char* v = env("LONGSTREAM_NO_INT64"); v && lookup(kFlag, v, "LONGSTREAM_NO_INT64")) o.int64 = false;
  if (const char* v = env("LONGSTREAM_NO_COOPMAT"); v && lookup(kFlag, v, "LONGSTREAM_NO_COOPMAT"))
    o.cooperative_matrix = false;
  if (const char* v = env("LONGSTREAM_NO_FUSE_QKV"); v && lookup(kFlag, v, "LONGSTREAM_NO_FUSE_QKV")) o.fuse_qkv = false;
  if (const char* v = env("LONGSTREAM_FUSE_LN")) o.fuse_ln = lookup(kSwitch, v, "LONGSTREAM_FUSE_LN");
  return o;
}

KernelPolicy resolve_kernel_policy(const DeviceCaps& c, const KernelOverrides& o) {
  const std::string source = source_of(o);
  KernelPolicy p;
  p.subgroups = o.subgroups.value_or(subgroups_possible(c));
  if (p.subgroups && !subgroups_possible(c)) refuse(c, source, "subgroups=on needs subgroup arithmetic in compute shaders");
  p.fp16 = o.fp16.value_or(fp16_possible(c));
  if (p.fp16 && !fp16_possible(c)) refuse(c, source, "f16=on needs shaderFloat16 and 16-bit storage buffers");
  p.int64 = o.int64.value_or(int64_possible(c));
  if (p.int64 && !int64_possible(c)) refuse(c, source, "int64=on needs shaderInt64");
  // Tensor cores where the device has usable NV shapes and passed the start-up self-test.
  const std::string fragments = real_fragments_problem(c);
  p.cooperative_matrix = o.cooperative_matrix.value_or(fragments.empty() && p.fp16);
  if (p.cooperative_matrix && !fragments.empty()) throw KernelPolicyError(source + " (coopmat=on): " + c.name + " " + fragments);
  if (p.cooperative_matrix && !p.fp16) throw KernelPolicyError(source + " (coopmat=on): needs f16, which f16=off switches off");

  // Defaults: the fastest family the device can run (never the emulated fragments).
  const bool cpu = c.type == VK_PHYSICAL_DEVICE_TYPE_CPU;
  p.gemm = p.cooperative_matrix ? GemmKernel::CooperativeMatrix : cpu ? GemmKernel::RegisterBlocked : GemmKernel::SharedTiled;
  if (p.gemm == GemmKernel::RegisterBlocked && !gemm_problem(c, p).empty()) p.gemm = GemmKernel::RegisterBlockedNoSubgroups;
  p.attention = cpu ? AttentionKernel::Lanes : p.cooperative_matrix ? AttentionKernel::Flash : AttentionKernel::Tiled;
  if (p.attention == AttentionKernel::Flash && !attention_problem(c, p).empty()) p.attention = AttentionKernel::Tiled;
  if (!attention_problem(c, p).empty())
    p.attention = p.attention == AttentionKernel::Lanes ? AttentionKernel::Simple : AttentionKernel::TiledNoSubgroups;
  p.norm = NormKernel::Subgroup;
  if (!norm_problem(c, p).empty()) p.norm = NormKernel::Shared;

  if (o.gemm) p.gemm = *o.gemm;
  if (o.attention) p.attention = *o.attention;
  if (o.norm) p.norm = *o.norm;
  p.fuse_qkv = o.fuse_qkv.value_or(true);  // any device: the fused kernel needs nothing the separate ones do not
  p.fuse_ln = o.fuse_ln.value_or(!cpu);     // did not pay on lavapipe (docs/performance.md)
  if (p.gemm == GemmKernel::CooperativeMatrix)
    if (const std::string e = coopmat_refusal(c, p); !e.empty()) throw KernelPolicyError(source + " (gemm=coopmat): " + e);
  if (p.attention == AttentionKernel::Flash)
    if (const std::string e = coopmat_refusal(c, p); !e.empty()) throw KernelPolicyError(source + " (attention=flash): " + e);
  if (auto e = gemm_problem(c, p); !e.empty()) refuse(c, source + " (gemm=" + name_of(kGemm, p.gemm) + ")", e);
  if (auto e = attention_problem(c, p); !e.empty())
    refuse(c, source + " (attention=" + name_of(kAttention, p.attention) + ")", e);
  if (auto e = norm_problem(c, p); !e.empty()) refuse(c, source + " (norm=" + name_of(kNorm, p.norm) + ")", e);
  return p;
}

void check_kernel_policy(const DeviceCaps& c, const KernelPolicy& p) {
  if (p.subgroups && !subgroups_possible(c)) refuse(c, "subgroups=on", "needs subgroup arithmetic in compute shaders");
  if (p.fp16 && !fp16_possible(c)) refuse(c, "f16=on", "needs shaderFloat16 and 16-bit storage buffers");
  if (p.int64 && !int64_possible(c)) refuse(c, "int64=on", "needs shaderInt64");
  if (p.cooperative_matrix)
    if (const std::string e = real_fragments_problem(c); !e.empty()) throw KernelPolicyError("coopmat=on: " + c.name + " " + e);
  if (p.gemm == GemmKernel::CooperativeMatrix)
    if (const std::string e = coopmat_refusal(c, p); !e.empty()) throw KernelPolicyError("gemm=coopmat: " + e);
  if (p.attention == AttentionKernel::Flash)
    if (const std::string e = coopmat_refusal(c, p); !e.empty()) throw KernelPolicyError("attention=flash: " + e);
  if (auto e = gemm_problem(c, p); !e.empty()) refuse(c, std::string("gemm=") + name_of(kGemm, p.gemm), e);
  if (auto e = attention_problem(c, p); !e.empty()) refuse(c, std::string("attention=") + name_of(kAttention, p.attention), e);
  if (auto e = norm_problem(c, p); !e.empty()) refuse(c, std::string("norm=") + name_of(kNorm, p.norm), e);
}

std::vector<std::pair<std::string, std::vector<std::string>>> kernel_override_values() {
  auto names = [](const auto& table) {
    std::vector<std::string> v;
    for (const auto& e : table) v.push_back(e.name);
    return v;
  };
  return {{"gemm", names(kGemm)},           {"attention", names(kAttention)}, {"norm", names(kNorm)},
          {"subgroups", names(kSwitch)},    {"f16", names(kSwitch)},          {"int64", names(kSwitch)},
          {"coopmat", names(kSwitch)},      {"fuse-qkv", names(kSwitch)},     {"fuse-ln", names(kSwitch)}};
}

std::string kernel_override_help() {
  return "gemm=" + allowed(kGemm) + "; attention=" + allowed(kAttention) + "; norm=" + allowed(kNorm) +
         "; subgroups, f16, int64, coopmat, fuse-qkv, fuse-ln=on|off";
}

}  // namespace longstream::vk
