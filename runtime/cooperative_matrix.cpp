#include "runtime/cooperative_matrix.hpp"

#include <algorithm>
#include <vector>

#include "shaders/shader_interface.hpp"

namespace longstream::vk {
namespace {

bool usable(const CooperativeMatrixShape& s, FragmentApi api) {
  auto side = [](uint32_t v) { return v >= 8 && v <= 32 && v % 8 == 0; };
  return s.api == fragment_api_name(api) && s.a == "f16" && s.b == "f16" && s.c == "f32" && s.result == "f32" &&
         s.scope == "subgroup" && side(s.m) && side(s.n) && side(s.k);
}

const char* extension_name(FragmentApi api) {
  return api == FragmentApi::Nv ? "VK_NV_cooperative_matrix" : "VK_KHR_cooperative_matrix";
}

}  // namespace

std::vector<FragmentShape> usable_fragment_shapes(const DeviceCaps& caps, FragmentApi api) {
  std::vector<FragmentShape> out;
  if (!caps.offers(api)) return out;
  for (const auto& s : caps.cooperative_matrix_shapes) {
    const FragmentShape f{s.m, s.n, s.k};
    if (usable(s, api) && std::find(out.begin(), out.end(), f) == out.end()) out.push_back(f);
  }
  return out;
}

bool khr_kernels_built() { return shaders::kKhrModulesBuilt; }

FragmentShape emulated_fragment_shape() { return {16, 16, 16}; }

std::string real_fragments_problem(const DeviceCaps& caps, FragmentApi api) {
  const std::string ext = extension_name(api);
  if (api == FragmentApi::Khr && !shaders::kKhrModulesBuilt)
    return "has no KHR kernels in this build (configure with -DLONGSTREAM_GLSLANG_KHR=<glslang >= 13>)";
  if (!caps.offers(api)) return "lacks " + ext + " (with its cooperativeMatrix feature)";
  if (!caps.vulkan_memory_model) return "lacks vulkanMemoryModel, which cooperative-matrix modules declare";
  if (!caps.shader_float16 || !caps.storage_buffer_16bit) return "lacks shaderFloat16 or 16-bit storage buffers";
  if (usable_fragment_shapes(caps, api).empty())
    return "lists no " + std::string(fragment_api_name(api)) +
           " f16*f16+f32->f32 subgroup shape with sides from 8 to 32 in multiples of 8";
  const FragmentApiState& f = caps.fragments(api);
  switch (f.self_test) {
    case FragmentSelfTestState::Passed:
      if (!f.faster_than_tiled) return "has " + ext + " fragments slower than the tiled GEMM (" + f.timing_detail + ")";
      return "";
    case FragmentSelfTestState::Failed: return "failed the cooperative-matrix self-test (" + f.self_test_detail + ")";
    case FragmentSelfTestState::NotRun: break;
  }
  return "has not run the " + ext + " self-test (a device runs it at creation unless coopmat is off)";
}

std::string real_fragments_problem(const DeviceCaps& caps) {
  if (!caps.khr_cooperative_matrix && !caps.nv_cooperative_matrix)
    return "lacks VK_KHR_cooperative_matrix and VK_NV_cooperative_matrix (with their cooperativeMatrix feature)";
  const std::string khr = real_fragments_problem(caps, FragmentApi::Khr), nv = real_fragments_problem(caps, FragmentApi::Nv);
  if (khr.empty() || nv.empty()) return "";
  return caps.khr_cooperative_matrix || !caps.nv_cooperative_matrix ? khr : nv;
}

std::optional<FragmentApi> preferred_fragment_api(const DeviceCaps& caps) {
  for (FragmentApi api : {FragmentApi::Khr, FragmentApi::Nv})
    if (real_fragments_problem(caps, api).empty()) return api;
  return std::nullopt;
}

}  // namespace longstream::vk
