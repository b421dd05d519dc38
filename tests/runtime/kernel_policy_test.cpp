// The kernel policy: defaults from capabilities (no device needed), overrides by name,
// and refusals that name what is allowed or what the device lacks.
#include <gtest/gtest.h>

#include <cstdlib>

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
            "gemm=regblock attention=lanes norm=subgroup subgroups=on f16=on int64=on coopmat=off");
  EXPECT_EQ(resolve_kernel_policy(gpu_like()).describe(),
            "gemm=tiled attention=tiled norm=subgroup subgroups=on f16=on int64=on coopmat=off");
  EXPECT_EQ(resolve_kernel_policy(swiftshader_like()).describe(),
            "gemm=regblock attention=lanes norm=subgroup subgroups=on f16=off int64=off coopmat=off");
  EXPECT_EQ(resolve_kernel_policy(bare()).describe(),
            "gemm=regblock-nosubgroups attention=simple norm=shared subgroups=off f16=off int64=off coopmat=off");
  DeviceCaps no_control = gpu_like();
  no_control.subgroup_size_control = false;  // reductions need a pinned size
  EXPECT_EQ(resolve_kernel_policy(no_control).norm, NormKernel::Shared);
}

TEST(KernelPolicy, SwitchingSubgroupsOffChangesEveryDefault) {
  auto p = resolve_kernel_policy(lavapipe_like(), parse_kernel_overrides("subgroups=off"));
  EXPECT_EQ(p.describe(),
            "gemm=regblock-nosubgroups attention=simple norm=shared subgroups=off f16=on int64=on coopmat=off");
  auto g = resolve_kernel_policy(gpu_like(), parse_kernel_overrides("subgroups=off,f16=off"));
  EXPECT_EQ(g.describe(),
            "gemm=tiled attention=tiled-nosubgroups norm=shared subgroups=off f16=off int64=on coopmat=off");
}

// int64=off keeps every kernel family and selects the no-int64 variants of the CPU kernels.
TEST(KernelPolicy, Int64IsASwitchOfItsOwn) {
  auto p = resolve_kernel_policy(lavapipe_like(), parse_kernel_overrides("int64=off"));
  EXPECT_EQ(p.describe(), "gemm=regblock attention=lanes norm=subgroup subgroups=on f16=on int64=off coopmat=off");
  EXPECT_NE(error_of(swiftshader_like(), "int64=on").find("int64=on needs shaderInt64"), std::string::npos);
  KernelPolicy q = resolve_kernel_policy(swiftshader_like());
  EXPECT_NO_THROW(check_kernel_policy(swiftshader_like(), q));
  q.int64 = true;
  EXPECT_THROW(check_kernel_policy(swiftshader_like(), q), KernelPolicyError);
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

TEST(KernelPolicy, UnknownKeysAndValuesNameWhatIsAllowed) {
  EXPECT_EQ(error_of(lavapipe_like(), "gemm=fast"),
            "--kernels gemm: unknown value 'fast' (allowed: regblock, regblock-nosubgroups, tiled)");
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
  EXPECT_NE(error_of(gpu_like(), "coopmat=on").find("no cooperative-matrix kernels"), std::string::npos);
  KernelPolicy p = resolve_kernel_policy(lavapipe_like());
  p.attention = AttentionKernel::Lanes;
  EXPECT_THROW(check_kernel_policy(bare(), p), KernelPolicyError);
  EXPECT_NO_THROW(check_kernel_policy(lavapipe_like(), p));
}

// The fused flash kernel: its emulation runs wherever f16 storage and fixed-size subgroup
// shuffles exist and is never a default; the real one needs cooperative matrices.
TEST(KernelPolicy, FlashAttentionNeedsItsFragments) {
  EXPECT_EQ(resolve_kernel_policy(lavapipe_like(), parse_kernel_overrides("attention=flash-emulated")).attention,
            AttentionKernel::FlashEmulated);
  EXPECT_EQ(resolve_kernel_policy(gpu_like(), parse_kernel_overrides("attention=flash-emulated")).attention,
            AttentionKernel::FlashEmulated);
  EXPECT_NE(error_of(swiftshader_like(), "attention=flash-emulated").find("needs f16 storage"), std::string::npos);
  EXPECT_NE(error_of(lavapipe_like(), "f16=off,attention=flash-emulated").find("needs f16 storage"), std::string::npos);
  EXPECT_NE(error_of(lavapipe_like(), "subgroups=off,attention=flash-emulated").find("needs subgroup shuffles"),
            std::string::npos);
  EXPECT_NE(error_of(bare(), "attention=flash-emulated").find("bare does not offer"), std::string::npos);
  // Without cooperative matrices (coopmat=off: every device until its self-test passes).
  EXPECT_NE(error_of(lavapipe_like(), "attention=flash").find("needs cooperative matrices (coopmat=on"), std::string::npos);
  EXPECT_NE(error_of(gpu_like(), "attention=flash").find("NVIDIA H100 does not offer"), std::string::npos);
  EXPECT_EQ(resolve_kernel_policy(gpu_like()).attention, AttentionKernel::Tiled);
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
  EXPECT_EQ(o.gemm, GemmKernel::SharedTiled);
  EXPECT_EQ(o.subgroups, false);
  EXPECT_EQ(o.int64, false);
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
  EXPECT_FALSE(none.gemm || none.attention || none.norm || none.subgroups || none.fp16 || none.int64 ||
               none.cooperative_matrix);
}

}  // namespace
}  // namespace longstream::vk
