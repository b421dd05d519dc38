// The kernel policy: defaults from capabilities (no device needed), overrides by name,
// and refusals that name what is allowed or what the device lacks.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <iterator>
#include <fstream>
#include <sstream>
#include <type_traits>
#include <vector>

#include "runtime/kernel_policy.hpp"

namespace longstream::vk {
namespace {

DeviceCaps lavapipe_like() {
  DeviceCaps c;
  c.name = "llvmpipe";
  c.type = VK_PHYSICAL_DEVICE_TYPE_CPU;
  c.subgroup_size = c.min_subgroup_size = c.max_subgroup_size = 8;
  c.subgroup_in_compute = true;
  c.subgroup_size_control = true;
  c.subgroup_ops = VK_SUBGROUP_FEATURE_BASIC_BIT | VK_SUBGROUP_FEATURE_ARITHMETIC_BIT | VK_SUBGROUP_FEATURE_SHUFFLE_BIT;
  c.shader_float16 = c.storage_buffer_16bit = true;
  c.shader_int64 = true;
  return c;
}

DeviceCaps gpu_like() {
  DeviceCaps c = lavapipe_like();
  c.name = "NVIDIA H100";
  c.type = VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU;
  c.subgroup_size = c.min_subgroup_size = c.max_subgroup_size = 32;
  return c;
}

// SwiftShader (Chromium's): subgroups of 4 with shuffles and a pinnable size, no f16
// storage, no shaderInt64.
DeviceCaps swiftshader_like() {
  DeviceCaps c = lavapipe_like();
  c.name = "SwiftShader Device (Subzero)";
  c.subgroup_size = c.min_subgroup_size = c.max_subgroup_size = 4;
  c.shader_float16 = c.storage_buffer_16bit = false;
  c.shader_int64 = false;
  return c;
}

// Adds `api` with a 16x16x16 f16 shape whose fragment self-test ran with `state` (NotRun:
// the device was created with cooperative matrices off).
void add_fragments(DeviceCaps& c, FragmentApi api, FragmentSelfTestState state) {
  c.vulkan_memory_model = true;
  (api == FragmentApi::Nv ? c.nv_cooperative_matrix : c.khr_cooperative_matrix) = true;
  c.cooperative_matrix_shapes.push_back({16, 16, 16, "f16", "f16", "f32", "f32", "subgroup", false, fragment_api_name(api)});
  FragmentApiState& f = c.fragments(api);
  f.enabled = state != FragmentSelfTestState::NotRun;
  f.self_test = state;
  if (state == FragmentSelfTestState::Passed) f.passed = {{16, 16, 16}};
  if (state == FragmentSelfTestState::Failed)
    f.self_test_detail = std::string("16x16x16 ") + fragment_api_name(api) + ", subgroup 32: FAILED";
}

// A GPU with VK_NV_cooperative_matrix only (16x16x16 f16), self-tested with `state`.
DeviceCaps tensor_core_gpu(FragmentSelfTestState state) {
  DeviceCaps c = gpu_like();
  add_fragments(c, FragmentApi::Nv, state);
  return c;
}

// No subgroup arithmetic, no f16, no int64.
DeviceCaps bare() {
  DeviceCaps c;
  c.name = "bare";
  c.type = VK_PHYSICAL_DEVICE_TYPE_CPU;
  c.subgroup_size = 4;
  return c;
}

std::string error_of(const DeviceCaps& caps, const std::string& overrides) {
  try {
    resolve_kernel_policy(caps, parse_kernel_overrides(overrides));
  } catch (const KernelPolicyError& e) {
    return e.what();
  }
  return "";
}

TEST(KernelPolicy, DefaultsFollowTheDevice) {
  EXPECT_EQ(resolve_kernel_policy(lavapipe_like()).describe(),
            "gemm=regblock attention=lanes norm=subgroup subgroups=on f16=on int64=on coopmat=off fuse-qkv=on fuse-ln=off");
  EXPECT_EQ(resolve_kernel_policy(gpu_like()).describe(),
            "gemm=tiled attention=tiled norm=subgroup subgroups=on f16=on int64=on coopmat=off fuse-qkv=on fuse-ln=on");
  EXPECT_EQ(resolve_kernel_policy(swiftshader_like()).describe(),
            "gemm=regblock attention=lanes norm=subgroup subgroups=on f16=off int64=off coopmat=off fuse-qkv=on fuse-ln=off");
  EXPECT_EQ(resolve_kernel_policy(bare()).describe(),
            "gemm=regblock-nosubgroups attention=simple norm=shared subgroups=off f16=off int64=off coopmat=off fuse-qkv=on fuse-ln=off");
  DeviceCaps no_control = gpu_like();
  no_control.subgroup_size_control = false;  // reductions need a pinned size
  EXPECT_EQ(resolve_kernel_policy(no_control).norm, NormKernel::Shared);
}

TEST(KernelPolicy, SwitchingSubgroupsOffChangesEveryDefault) {
  auto p = resolve_kernel_policy(lavapipe_like(), parse_kernel_overrides("subgroups=off"));
  EXPECT_EQ(p.describe(),
            "gemm=regblock-nosubgroups attention=simple norm=shared subgroups=off f16=on int64=on coopmat=off fuse-qkv=on fuse-ln=off");
  auto g = resolve_kernel_policy(gpu_like(), parse_kernel_overrides("subgroups=off,f16=off"));
  EXPECT_EQ(g.describe(),
            "gemm=tiled attention=tiled-nosubgroups norm=shared subgroups=off f16=off int64=on coopmat=off fuse-qkv=on fuse-ln=on");
}

// int64=off keeps every kernel family and selects the no-int64 variants of the CPU kernels.
TEST(KernelPolicy, Int64IsASwitchOfItsOwn) {
  auto p = resolve_kernel_policy(lavapipe_like(), parse_kernel_overrides("int64=off"));
  EXPECT_EQ(p.describe(), "gemm=regblock attention=lanes norm=subgroup subgroups=on f16=on int64=off coopmat=off fuse-qkv=on fuse-ln=off");
  EXPECT_NE(error_of(swiftshader_like(), "int64=on").find("int64=on needs shaderInt64"), std::string::npos);
  KernelPolicy q = resolve_kernel_policy(swiftshader_like());
  EXPECT_NO_THROW(check_kernel_policy(swiftshader_like(), q));
  q.int64 = true;
  EXPECT_THROW(check_kernel_policy(swiftshader_like(), q), KernelPolicyError);
}

TEST(KernelPolicy, TheQkvFusionIsOnEverywhereAndASwitch) {
  for (const DeviceCaps& c : {lavapipe_like(), gpu_like(), swiftshader_like(), bare(), tensor_core_gpu(FragmentSelfTestState::Passed)})
    EXPECT_TRUE(resolve_kernel_policy(c).fuse_qkv) << c.name;
  EXPECT_FALSE(resolve_kernel_policy(lavapipe_like(), parse_kernel_overrides("fuse-qkv=off")).fuse_qkv);
  EXPECT_NE(error_of(lavapipe_like(), "fuse-qkv=maybe").find("fuse-qkv: unknown value 'maybe' (allowed: on, off)"),
            std::string::npos);
  setenv("LONGSTREAM_NO_FUSE_QKV", "1", 1);
  EXPECT_EQ(environment_kernel_overrides().get(&KernelPolicy::fuse_qkv), false);
  unsetenv("LONGSTREAM_NO_FUSE_QKV");
}

TEST(KernelPolicy, TheLayerNormFusionIsTheGpuDefaultAndASwitch) {
  EXPECT_FALSE(resolve_kernel_policy(lavapipe_like()).fuse_ln);
  EXPECT_TRUE(resolve_kernel_policy(gpu_like()).fuse_ln);
  EXPECT_TRUE(resolve_kernel_policy(lavapipe_like(), parse_kernel_overrides("fuse-ln=on")).fuse_ln);
  EXPECT_FALSE(resolve_kernel_policy(gpu_like(), parse_kernel_overrides("fuse-ln=off")).fuse_ln);
  setenv("LONGSTREAM_FUSE_LN", "on", 1);
  EXPECT_EQ(environment_kernel_overrides().get(&KernelPolicy::fuse_ln), true);
  setenv("LONGSTREAM_FUSE_LN", "sometimes", 1);
  EXPECT_THROW(environment_kernel_overrides(), KernelPolicyError);
  unsetenv("LONGSTREAM_FUSE_LN");
}

TEST(KernelPolicy, OverridesChooseAKernel) {
  auto p = resolve_kernel_policy(lavapipe_like(), parse_kernel_overrides("gemm=tiled,attention=simple,norm=shared"));
  EXPECT_EQ(p.gemm, GemmKernel::SharedTiled);
  EXPECT_EQ(p.attention, AttentionKernel::Simple);
  EXPECT_EQ(p.norm, NormKernel::Shared);
  // Later overrides win.
  auto both = parse_kernel_overrides("gemm=tiled", "LONGSTREAM_GEMM").then(parse_kernel_overrides("gemm=regblock"));
  EXPECT_EQ(resolve_kernel_policy(lavapipe_like(), both).gemm, GemmKernel::RegisterBlocked);
}

// The CPU default follows the start-up load timing (runtime/load_timing.hpp); an override wins.
TEST(KernelPolicy, CpuGemmReadsThroughTexelsWhereTheTimingSaysSo) {
  DeviceCaps c = lavapipe_like();
  EXPECT_EQ(resolve_kernel_policy(c).gemm, GemmKernel::RegisterBlocked);
  c.texel_loads_timed = c.texel_loads_faster = true;
  EXPECT_EQ(resolve_kernel_policy(c).gemm, GemmKernel::RegisterBlockedTexel);
  EXPECT_EQ(resolve_kernel_policy(c, parse_kernel_overrides("gemm=regblock")).gemm, GemmKernel::RegisterBlocked);
  // Without pinned shuffles neither register-blocked kernel with subgroups can run.
  c.subgroup_size_control = false;
  c.min_subgroup_size = 4;
  EXPECT_EQ(resolve_kernel_policy(c).gemm, GemmKernel::RegisterBlockedNoSubgroups);
  EXPECT_THROW(resolve_kernel_policy(c, parse_kernel_overrides("gemm=regblock-texel")), KernelPolicyError);
}

TEST(KernelPolicy, UnknownKeysAndValuesNameWhatIsAllowed) {
  EXPECT_EQ(error_of(lavapipe_like(), "gemm=fast"),
            "--kernels gemm: unknown value 'fast' (allowed: regblock, regblock-texel, regblock-nosubgroups, tiled, coopmat, coopmat-emulated)");
  EXPECT_EQ(error_of(lavapipe_like(), "attention=fast"),
            "--kernels attention: unknown value 'fast' (allowed: simple, lanes, tiled, tiled-nosubgroups, flash, flash-emulated)");
  EXPECT_NE(error_of(lavapipe_like(), "gem=tiled").find("unknown key 'gem' (keys: gemm, attention, norm"), std::string::npos);
  EXPECT_NE(error_of(lavapipe_like(), "tiled").find("is not key=value"), std::string::npos);
  EXPECT_NE(error_of(lavapipe_like(), "subgroups=maybe").find("(allowed: on, off)"), std::string::npos);
}

TEST(KernelPolicy, KernelsTheDeviceCannotRunAreRefused) {
  EXPECT_NE(error_of(bare(), "gemm=regblock").find("needs subgroup shuffles"), std::string::npos);
  EXPECT_NE(error_of(bare(), "attention=lanes").find("bare does not offer"), std::string::npos);
  EXPECT_NE(error_of(bare(), "f16=on").find("shaderFloat16"), std::string::npos);
  EXPECT_NE(error_of(lavapipe_like(), "subgroups=off,norm=subgroup").find("norm=subgroup"), std::string::npos);
  EXPECT_EQ(error_of(gpu_like(), "coopmat=on"),
            "--kernels coopmat=on (coopmat=on): NVIDIA H100 lacks VK_KHR_cooperative_matrix and VK_NV_cooperative_matrix "
            "(with their cooperativeMatrix feature)");
  KernelPolicy p = resolve_kernel_policy(lavapipe_like());
  p.attention = AttentionKernel::Lanes;
  EXPECT_THROW(check_kernel_policy(bare(), p), KernelPolicyError);
  EXPECT_NO_THROW(check_kernel_policy(lavapipe_like(), p));
}

TEST(KernelPolicy, CooperativeMatrixGemmIsTheDefaultOnlyWhereTheSelfTestPassed) {
  const DeviceCaps passed = tensor_core_gpu(FragmentSelfTestState::Passed);
  EXPECT_EQ(resolve_kernel_policy(passed).describe(),
            "gemm=coopmat attention=flash norm=subgroup subgroups=on f16=on int64=on coopmat=nv fuse-qkv=on fuse-ln=on");
  // Switched off: by the key, by forcing f32, by the environment.
  EXPECT_EQ(resolve_kernel_policy(passed, parse_kernel_overrides("coopmat=off")).describe(),
            "gemm=tiled attention=tiled norm=subgroup subgroups=on f16=on int64=on coopmat=off fuse-qkv=on fuse-ln=on");
  EXPECT_EQ(resolve_kernel_policy(passed, parse_kernel_overrides("f16=off")).gemm, GemmKernel::SharedTiled);
  setenv("LONGSTREAM_NO_COOPMAT", "1", 1);
  const KernelOverrides env = environment_kernel_overrides();
  unsetenv("LONGSTREAM_NO_COOPMAT");
  EXPECT_EQ(env.get(&KernelPolicy::cooperative_matrix), CoopmatApi::Off);
  EXPECT_EQ(resolve_kernel_policy(passed, env).gemm, GemmKernel::SharedTiled);
  EXPECT_EQ(error_of(passed, "coopmat=off,gemm=coopmat"),
            "--kernels coopmat=off,gemm=coopmat (gemm=coopmat): cooperative matrices are switched off (coopmat=off or "
            "LONGSTREAM_NO_COOPMAT)");
  EXPECT_NE(error_of(passed, "f16=off,gemm=coopmat").find("f16 is switched off"), std::string::npos);
  EXPECT_NE(error_of(passed, "f16=off,coopmat=on").find("needs f16"), std::string::npos);
  EXPECT_EQ(resolve_kernel_policy(passed, parse_kernel_overrides("gemm=regblock")).cooperative_matrix, CoopmatApi::Nv);

  // A failed or missing self-test: never the default, and refused when asked for, saying why.
  const DeviceCaps failed = tensor_core_gpu(FragmentSelfTestState::Failed);
  EXPECT_EQ(resolve_kernel_policy(failed).describe(),
            "gemm=tiled attention=tiled norm=subgroup subgroups=on f16=on int64=on coopmat=off fuse-qkv=on fuse-ln=on");
  EXPECT_EQ(error_of(failed, "gemm=coopmat"),
            "--kernels gemm=coopmat (gemm=coopmat): NVIDIA H100 failed the cooperative-matrix self-test (16x16x16 NV, "
            "subgroup 32: FAILED)");
  EXPECT_EQ(error_of(failed, "coopmat=on"),
            "--kernels coopmat=on (coopmat=on): NVIDIA H100 failed the cooperative-matrix self-test (16x16x16 NV, "
            "subgroup 32: FAILED)");
  EXPECT_NE(error_of(tensor_core_gpu(FragmentSelfTestState::NotRun), "coopmat=on").find("has not run the VK_NV_cooperative_matrix self-test"),
            std::string::npos);
  EXPECT_NE(error_of(lavapipe_like(), "coopmat=on").find("llvmpipe lacks VK_KHR_cooperative_matrix and VK_NV_cooperative_matrix"),
            std::string::npos);
  KernelPolicy p = resolve_kernel_policy(passed);
  EXPECT_NO_THROW(check_kernel_policy(passed, p));
  EXPECT_THROW(check_kernel_policy(failed, p), KernelPolicyError);
  p.cooperative_matrix = CoopmatApi::Off;
  EXPECT_THROW(check_kernel_policy(passed, p), KernelPolicyError);  // gemm=coopmat with coopmat=off
}

// The fragment shapes are part of the policy: those of the extension in use that passed the
// device's self-test while coopmat is on, none otherwise; the emulation's shape is fixed.
TEST(KernelPolicy, TheRealFragmentShapesArePartOfThePolicy) {
  using Shapes = std::vector<FragmentShape>;
  DeviceCaps passed = tensor_core_gpu(FragmentSelfTestState::Passed);
  EXPECT_EQ(resolve_kernel_policy(passed).real_fragments, (Shapes{{16, 16, 16}}));
  EXPECT_EQ(resolve_kernel_policy(passed).fragments(false), (Shapes{{16, 16, 16}}));
  EXPECT_TRUE(resolve_kernel_policy(passed, parse_kernel_overrides("coopmat=off")).real_fragments.empty());
  EXPECT_TRUE(resolve_kernel_policy(lavapipe_like()).real_fragments.empty());
  EXPECT_THROW(resolve_kernel_policy(lavapipe_like()).fragments(false), std::logic_error);
  EXPECT_EQ(resolve_kernel_policy(lavapipe_like()).fragments(true), (Shapes{emulated_fragment_shape()}));
  // Two listed shapes, one failed its self-test: only the one that passed.
  passed.cooperative_matrix_shapes.push_back({16, 8, 16, "f16", "f16", "f32", "f32", "subgroup", false, "NV"});
  passed.nv_fragments.passed = {{16, 8, 16}};
  EXPECT_EQ(resolve_kernel_policy(passed).real_fragments, (Shapes{{16, 8, 16}}));
  KernelPolicy set = resolve_kernel_policy(passed);
  set.real_fragments.clear();
  EXPECT_EQ(check_kernel_policy(passed, set).real_fragments, (Shapes{{16, 8, 16}}));
  passed.cooperative_matrix_shapes.clear();  // no usable shape: the real kernels are refused
  EXPECT_NE(error_of(passed, "coopmat=on").find("f16*f16+f32->f32 subgroup shape"), std::string::npos);
}

// Both extensions: KHR by default where its fragments passed (the one AMD, Intel and
// NVIDIA share), NV where only NV's did; coopmat=nv|khr picks one, refused where it cannot.
TEST(KernelPolicy, CoopmatPicksTheExtension) {
  if (!khr_kernels_built()) GTEST_SKIP() << "this build has no KHR kernels (no glslang >= 13 configured)";
  DeviceCaps both = tensor_core_gpu(FragmentSelfTestState::Passed);
  add_fragments(both, FragmentApi::Khr, FragmentSelfTestState::Passed);
  EXPECT_EQ(resolve_kernel_policy(both).cooperative_matrix, CoopmatApi::Khr);
  EXPECT_EQ(resolve_kernel_policy(both).fragment_api(), FragmentApi::Khr);
  EXPECT_EQ(resolve_kernel_policy(both, parse_kernel_overrides("coopmat=on")).cooperative_matrix, CoopmatApi::Khr);
  const KernelPolicy nv = resolve_kernel_policy(both, parse_kernel_overrides("coopmat=nv"));
  EXPECT_EQ(nv.cooperative_matrix, CoopmatApi::Nv);
  EXPECT_EQ(nv.gemm, GemmKernel::CooperativeMatrix);
  EXPECT_EQ(nv.attention, AttentionKernel::Flash);
  EXPECT_NE(nv.describe().find("coopmat=nv"), std::string::npos);

  DeviceCaps khr_failed = tensor_core_gpu(FragmentSelfTestState::Passed);
  add_fragments(khr_failed, FragmentApi::Khr, FragmentSelfTestState::Failed);
  EXPECT_EQ(resolve_kernel_policy(khr_failed).cooperative_matrix, CoopmatApi::Nv);
  EXPECT_EQ(error_of(khr_failed, "coopmat=khr"),
            "--kernels coopmat=khr (coopmat=khr): NVIDIA H100 failed the cooperative-matrix self-test (16x16x16 KHR, "
            "subgroup 32: FAILED)");

  // AMD- and Intel-like: KHR only.
  DeviceCaps khr_only = gpu_like();
  add_fragments(khr_only, FragmentApi::Khr, FragmentSelfTestState::Passed);
  EXPECT_EQ(resolve_kernel_policy(khr_only).describe(),
            "gemm=coopmat attention=flash norm=subgroup subgroups=on f16=on int64=on coopmat=khr fuse-qkv=on fuse-ln=on");
  EXPECT_NE(error_of(khr_only, "coopmat=nv").find("lacks VK_NV_cooperative_matrix"), std::string::npos);

  // Fragments that passed but were slower than the tiled GEMM (drivers without the
  // hardware): never the default, refused when asked for, saying so.
  khr_only.khr_fragments.faster_than_tiled = false;
  khr_only.khr_fragments.timing_detail = "fragments 2.0 ms, tiled 1.0 ms";
  EXPECT_EQ(resolve_kernel_policy(khr_only).cooperative_matrix, CoopmatApi::Off);
  EXPECT_NE(error_of(khr_only, "coopmat=khr").find("slower than the tiled GEMM (fragments 2.0 ms, tiled 1.0 ms)"),
            std::string::npos);
}

// Which extensions a Device enables and self-tests: those the overrides leave it.
TEST(KernelPolicy, RealFragmentsAreWantedWhereTheOverridesAllowThem) {
  DeviceCaps both = tensor_core_gpu(FragmentSelfTestState::NotRun);
  add_fragments(both, FragmentApi::Khr, FragmentSelfTestState::NotRun);
  const bool khr = khr_kernels_built();
  EXPECT_TRUE(real_fragments_wanted(both, {}, FragmentApi::Nv));
  EXPECT_EQ(real_fragments_wanted(both, {}, FragmentApi::Khr), khr);
  EXPECT_FALSE(real_fragments_wanted(both, parse_kernel_overrides("coopmat=khr"), FragmentApi::Nv));
  EXPECT_TRUE(real_fragments_wanted(both, parse_kernel_overrides("coopmat=nv"), FragmentApi::Nv));
  EXPECT_FALSE(real_fragments_wanted(both, parse_kernel_overrides("coopmat=nv"), FragmentApi::Khr));
  EXPECT_FALSE(real_fragments_wanted(both, parse_kernel_overrides("coopmat=off"), FragmentApi::Nv));
  EXPECT_FALSE(real_fragments_wanted(both, parse_kernel_overrides("f16=off"), FragmentApi::Khr));
  EXPECT_FALSE(real_fragments_wanted(gpu_like(), {}, FragmentApi::Khr));
}

TEST(KernelPolicy, EmulatedCooperativeMatrixGemmRunsWhereF16AndPinnedShufflesAre) {
  auto p = resolve_kernel_policy(lavapipe_like(), parse_kernel_overrides("gemm=coopmat-emulated"));
  EXPECT_EQ(p.describe(), "gemm=coopmat-emulated attention=lanes norm=subgroup subgroups=on f16=on int64=on coopmat=off fuse-qkv=on fuse-ln=off");
  // Never a default, not even on a device whose real fragments passed.
  EXPECT_NE(resolve_kernel_policy(lavapipe_like()).gemm, GemmKernel::CooperativeMatrixEmulated);
  EXPECT_EQ(resolve_kernel_policy(tensor_core_gpu(FragmentSelfTestState::Passed), parse_kernel_overrides("gemm=coopmat-emulated")).gemm,
            GemmKernel::CooperativeMatrixEmulated);
  EXPECT_EQ(error_of(swiftshader_like(), "gemm=coopmat-emulated"),
            "--kernels gemm=coopmat-emulated (gemm=coopmat-emulated): needs f16 (shaderFloat16 and 16-bit storage, not "
            "switched off by f16=off), which SwiftShader Device (Subzero) does not offer");
  EXPECT_NE(error_of(lavapipe_like(), "gemm=coopmat-emulated,f16=off").find("needs f16"), std::string::npos);
  EXPECT_NE(error_of(lavapipe_like(), "gemm=coopmat-emulated,subgroups=off").find("needs subgroup shuffles"), std::string::npos);
  EXPECT_NE(error_of(bare(), "gemm=coopmat-emulated").find("bare does not offer"), std::string::npos);
  p.fp16 = false;
  EXPECT_THROW(check_kernel_policy(lavapipe_like(), p), KernelPolicyError);
}

// The fused flash kernel: its emulation runs wherever f16 storage and fixed-size subgroup
// shuffles exist and is never a default; the real one needs cooperative matrices.
TEST(KernelPolicy, FlashAttentionNeedsItsFragments) {
  EXPECT_EQ(resolve_kernel_policy(lavapipe_like(), parse_kernel_overrides("attention=flash-emulated")).attention,
            AttentionKernel::FlashEmulated);
  EXPECT_EQ(resolve_kernel_policy(gpu_like(), parse_kernel_overrides("attention=flash-emulated")).attention,
            AttentionKernel::FlashEmulated);
  EXPECT_NE(error_of(swiftshader_like(), "attention=flash-emulated").find("needs f16"), std::string::npos);
  EXPECT_NE(error_of(lavapipe_like(), "f16=off,attention=flash-emulated").find("needs f16"), std::string::npos);
  EXPECT_NE(error_of(lavapipe_like(), "subgroups=off,attention=flash-emulated").find("needs subgroup shuffles"),
            std::string::npos);
  EXPECT_NE(error_of(bare(), "attention=flash-emulated").find("bare does not offer"), std::string::npos);
  // Without cooperative matrices (coopmat=off: every device until its self-test passes).
  EXPECT_NE(error_of(lavapipe_like(), "attention=flash").find("llvmpipe lacks VK_KHR_cooperative_matrix and VK_NV_cooperative_matrix"),
            std::string::npos);
  EXPECT_EQ(resolve_kernel_policy(gpu_like()).attention, AttentionKernel::Tiled);
  // The real kernel: the default only where the fragments' self-test passed and coopmat is on.
  const DeviceCaps passed = tensor_core_gpu(FragmentSelfTestState::Passed);
  EXPECT_EQ(resolve_kernel_policy(passed).attention, AttentionKernel::Flash);
  EXPECT_EQ(resolve_kernel_policy(passed, parse_kernel_overrides("coopmat=off")).attention, AttentionKernel::Tiled);
  EXPECT_EQ(error_of(passed, "coopmat=off,attention=flash"),
            "--kernels coopmat=off,attention=flash (attention=flash): cooperative matrices are switched off (coopmat=off "
            "or LONGSTREAM_NO_COOPMAT)");
  EXPECT_EQ(resolve_kernel_policy(tensor_core_gpu(FragmentSelfTestState::Failed)).attention, AttentionKernel::Tiled);
  EXPECT_NE(error_of(tensor_core_gpu(FragmentSelfTestState::Failed), "attention=flash").find("failed the cooperative-matrix self-test"),
            std::string::npos);
  KernelPolicy p = resolve_kernel_policy(lavapipe_like());
  p.attention = AttentionKernel::FlashEmulated;
  EXPECT_NO_THROW(check_kernel_policy(lavapipe_like(), p));
  KernelPolicy s = resolve_kernel_policy(swiftshader_like());
  s.attention = AttentionKernel::FlashEmulated;
  EXPECT_THROW(check_kernel_policy(swiftshader_like(), s), KernelPolicyError);
}

// The environment reader itself (the engine reads it once, when a device is created).
TEST(KernelPolicy, EnvironmentOverridesAreValidated) {
  setenv("LONGSTREAM_GEMM", "tiled", 1);
  setenv("LONGSTREAM_NO_SUBGROUPS", "1", 1);
  setenv("LONGSTREAM_NO_INT64", "yes", 1);
  auto o = environment_kernel_overrides();
  EXPECT_EQ(o.get(&KernelPolicy::gemm), GemmKernel::SharedTiled);
  EXPECT_EQ(o.get(&KernelPolicy::subgroups), false);
  EXPECT_EQ(o.get(&KernelPolicy::int64), false);
  setenv("LONGSTREAM_ATTENTION", "fast", 1);
  try {
    environment_kernel_overrides();
    ADD_FAILURE() << "expected an error";
  } catch (const KernelPolicyError& e) {
    EXPECT_STREQ(e.what(),
                 "LONGSTREAM_ATTENTION: unknown value 'fast' (allowed: simple, lanes, tiled, tiled-nosubgroups, flash, "
                 "flash-emulated)");
  }
  setenv("LONGSTREAM_ATTENTION", "simple", 1);
  setenv("LONGSTREAM_FORCE_FP32", "perhaps", 1);
  EXPECT_THROW(environment_kernel_overrides(), KernelPolicyError);
  for (const char* v :
       {"LONGSTREAM_GEMM", "LONGSTREAM_NO_SUBGROUPS", "LONGSTREAM_NO_INT64", "LONGSTREAM_ATTENTION", "LONGSTREAM_FORCE_FP32"})
    unsetenv(v);
  auto none = environment_kernel_overrides();
  EXPECT_TRUE(none.empty());
}

// Every row of the key table, every value: --kernels parses it, the policy reports it in
// describe() and fields(), the row's variable sets it, and the help and README name it.
TEST(KernelPolicy, EveryTableRowRoundTrips) {
  std::ifstream readme_file(std::string(LONGSTREAM_SOURCE_DIR) + "/README.md");
  std::stringstream readme;
  readme << readme_file.rdbuf();
  const std::string help = kernel_override_help();
  EXPECT_EQ(help,
            "gemm=regblock, regblock-texel, regblock-nosubgroups, tiled, coopmat, coopmat-emulated; attention=simple, lanes, tiled, "
            "tiled-nosubgroups, flash, flash-emulated; norm=subgroup, shared; coopmat=khr, nv, on, off; subgroups, f16, "
            "int64, fuse-qkv, fuse-ln=on|off");
  size_t readme_at = 0;
  for_each_kernel_key([&](const auto& row, size_t index) {
    const std::string key = row.key;
    SCOPED_TRACE(key);
    EXPECT_EQ(kernel_override_values().at(index).first, key);
    EXPECT_NE(help.find(key), std::string::npos);
    // README's table lists the rows in table order, each with its variable.
    const size_t line = readme.str().find("| `" + key + "` | `" + row.variable, readme_at);
    EXPECT_NE(line, std::string::npos);
    if (line != std::string::npos) readme_at = line;
    for (const auto& value : row.values) {
      const std::string setting = key + "=" + value.name;
      const KernelOverrides o = parse_kernel_overrides(setting);
      EXPECT_EQ(o.get(row.member), value.value) << setting;
      KernelPolicy p;
      o.apply_to(p);
      EXPECT_EQ(p.*row.member, value.value) << setting;
      std::istringstream described(p.describe());
      std::vector<std::string> words{std::istream_iterator<std::string>(described), {}};
      EXPECT_NE(std::find(words.begin(), words.end(), setting), words.end()) << p.describe();
      EXPECT_EQ(p.fields().at(index), std::make_pair(key, std::string(value.name)));
      if (row.kind == KernelVariable::Value) {
        setenv(row.variable, value.name, 1);
        EXPECT_EQ(environment_kernel_overrides().get(row.member), value.value) << row.variable;
      }
    }
    if (row.kind == KernelVariable::KillSwitch) {
      auto off = std::find_if(row.values.begin(), row.values.end(), [](const auto& v) { return v.name == std::string("off"); });
      ASSERT_NE(off, row.values.end()) << key << ": a kill switch needs a value named off";
      setenv(row.variable, "1", 1);
      EXPECT_EQ(environment_kernel_overrides().get(row.member), off->value) << row.variable << "=1 switches it off";
      setenv(row.variable, "0", 1);
      EXPECT_TRUE(environment_kernel_overrides().empty()) << row.variable << "=0 leaves the default";
    }
    setenv(row.variable, "bogus", 1);
    EXPECT_THROW(environment_kernel_overrides(), KernelPolicyError) << row.variable;
    unsetenv(row.variable);
    EXPECT_THROW(parse_kernel_overrides(key + "=bogus"), KernelPolicyError);
  });
  EXPECT_TRUE(environment_kernel_overrides().empty());
}

}  // namespace
}  // namespace longstream::vk
