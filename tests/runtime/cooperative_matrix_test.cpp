// Cooperative-matrix fragments: the shapes usable from what a device reports (fake caps),
// and the fragment self-test (shaders/coopmat_selftest.comp) of the emulated primitives on
// this device against the host reference. The real primitives need a GPU with
// VK_KHR_cooperative_matrix or VK_NV_cooperative_matrix; here only their refusal is tested.
#include <gtest/gtest.h>

#include <iostream>
#include <span>
#include <vector>

#include "runtime/cooperative_matrix.hpp"
#include "runtime/fragment_self_test.hpp"
#include "runtime/fragment_timing.hpp"
#include "tests/support/device_fixture.hpp"

namespace longstream::vk {
namespace {

using Shapes = std::vector<FragmentShape>;

CooperativeMatrixShape shape(uint32_t m, uint32_t n, uint32_t k, const char* api = "NV", const char* a = "f16",
                             const char* c = "f32") {
  return {m, n, k, a, a, c, c, "subgroup", false, api};
}

DeviceCaps nv_gpu() {
  DeviceCaps c;
  c.name = "NVIDIA H100";
  c.nv_cooperative_matrix = c.vulkan_memory_model = true;
  c.shader_float16 = c.storage_buffer_16bit = true;
  c.cooperative_matrix_shapes = {shape(16, 8, 16), shape(16, 16, 16, "NV", "f16", "f16"), shape(16, 16, 16),
                                 shape(8, 8, 32, "NV", "s8", "s32")};
  return c;
}

TEST(FragmentShape, UsableShapesAreTheF16OnesWithSidesFrom8To32) {
  EXPECT_EQ(usable_fragment_shapes(nv_gpu(), FragmentApi::Nv), (Shapes{{16, 8, 16}, {16, 16, 16}}));  // driver order
  DeviceCaps c = nv_gpu();
  c.cooperative_matrix_shapes = {shape(16, 16, 16, "NV", "f16", "f16"), shape(12, 16, 16), shape(16, 64, 16)};
  EXPECT_TRUE(usable_fragment_shapes(c, FragmentApi::Nv).empty());  // f16 accumulators, sides not multiples of 8 or over 32
  // Each extension's own shapes, and only where the device has the extension.
  c = nv_gpu();
  c.cooperative_matrix_shapes.push_back(shape(16, 16, 16, "KHR"));
  EXPECT_TRUE(usable_fragment_shapes(c, FragmentApi::Khr).empty());  // no khr_cooperative_matrix
  c.khr_cooperative_matrix = true;
  EXPECT_EQ(usable_fragment_shapes(c, FragmentApi::Khr), (Shapes{{16, 16, 16}}));
  c.nv_cooperative_matrix = false;
  EXPECT_TRUE(usable_fragment_shapes(c, FragmentApi::Nv).empty());
}

TEST(FragmentShape, RealFragmentsNeedTheExtensionAShapeAndThePassedSelfTest) {
  DeviceCaps c = nv_gpu();
  EXPECT_NE(real_fragments_problem(c, FragmentApi::Nv).find("self-test"), std::string::npos);
  c.nv_fragments.self_test = FragmentSelfTestState::Failed;
  c.nv_fragments.self_test_detail = "16x16x16 NV: FAILED";
  EXPECT_NE(real_fragments_problem(c, FragmentApi::Nv).find("failed the cooperative-matrix self-test (16x16x16 NV: FAILED)"),
            std::string::npos);
  c.nv_fragments.self_test = FragmentSelfTestState::Passed;
  EXPECT_EQ(real_fragments_problem(c, FragmentApi::Nv), "");
  EXPECT_EQ(real_fragments_problem(c), "");
  EXPECT_EQ(preferred_fragment_api(c), FragmentApi::Nv);
  c.shader_float16 = false;
  EXPECT_NE(real_fragments_problem(c, FragmentApi::Nv).find("shaderFloat16"), std::string::npos);
  c.shader_float16 = true;
  c.vulkan_memory_model = false;
  EXPECT_NE(real_fragments_problem(c, FragmentApi::Nv).find("vulkanMemoryModel"), std::string::npos);
  c = nv_gpu();
  c.nv_cooperative_matrix = false;
  EXPECT_NE(real_fragments_problem(c, FragmentApi::Nv).find("lacks VK_NV_cooperative_matrix"), std::string::npos);
  EXPECT_NE(real_fragments_problem(c).find("lacks VK_KHR_cooperative_matrix and VK_NV_cooperative_matrix"),
            std::string::npos);
  EXPECT_FALSE(preferred_fragment_api(c));
}

TEST(FragmentShape, KhrIsPreferredWhereBothPass) {
  DeviceCaps c = nv_gpu();
  c.khr_cooperative_matrix = true;
  c.cooperative_matrix_shapes.push_back(shape(16, 16, 16, "KHR"));
  c.nv_fragments.self_test = c.khr_fragments.self_test = FragmentSelfTestState::Passed;
  if (!khr_kernels_built()) {
    EXPECT_NE(real_fragments_problem(c, FragmentApi::Khr).find("no KHR kernels in this build"), std::string::npos);
    EXPECT_EQ(preferred_fragment_api(c), FragmentApi::Nv);
    return;
  }
  EXPECT_EQ(preferred_fragment_api(c), FragmentApi::Khr);
  c.khr_fragments.faster_than_tiled = false;  // a driver without the hardware
  EXPECT_EQ(preferred_fragment_api(c), FragmentApi::Nv);
  EXPECT_NE(real_fragments_problem(c, FragmentApi::Khr).find("slower than the tiled GEMM"), std::string::npos);
}

class FragmentSelfTestOnDevice : public testing::DeviceTest {};

TEST_F(FragmentSelfTestOnDevice, EmulatedFragmentsMatchTheHostReference) {
  LONGSTREAM_SKIP_WITHOUT_F16(ctx());
  const auto& caps = ctx().device().caps();
  if (!(caps.subgroup_ops & VK_SUBGROUP_FEATURE_SHUFFLE_BIT)) GTEST_SKIP() << "needs subgroup shuffles";
  const FragmentSelfTest t = run_emulated_fragment_self_test(ctx().device());
  EXPECT_TRUE(t.passed) << t.detail;
  EXPECT_LT(t.max_error, 1.0) << t.detail;
  EXPECT_NE(t.detail.find("16x16x16 emulated"), std::string::npos) << t.detail;
  std::cout << t.detail << "\n";
}

// Another shape drivers report (NVIDIA's 16x8x16: S in two fragments per 16 keys): the
// self-test's GEMM and attention cases (keys = lcm(n, k)) hold on the emulation too. (Intel's
// 8x16x16 and 8x8x32 passed as well when tried by hand; each shape costs ~11 s of llvmpipe
// compilation with a cold shader cache.)
TEST_F(FragmentSelfTestOnDevice, EmulatedFragmentsPassAtAnotherShape) {
  LONGSTREAM_SKIP_WITHOUT_F16(ctx());
  if (!(ctx().device().caps().subgroup_ops & VK_SUBGROUP_FEATURE_SHUFFLE_BIT)) GTEST_SKIP() << "needs subgroup shuffles";
  const FragmentSelfTest t = run_fragment_self_test(ctx().device(), std::nullopt, {16, 8, 16});
  EXPECT_TRUE(t.passed) << t.detail;
}

// The start-up timing against the tiled GEMM, on the emulation (a small side: lavapipe).
TEST_F(FragmentSelfTestOnDevice, TimingComparesAFragmentGemmWithTheTiledOne) {
  LONGSTREAM_SKIP_WITHOUT_F16(ctx());
  if (!(ctx().device().caps().subgroup_ops & VK_SUBGROUP_FEATURE_SHUFFLE_BIT)) GTEST_SKIP() << "needs subgroup shuffles";
  const FragmentShape shape = emulated_fragment_shape();
  const FragmentTiming t = time_fragments_against_tiled(ctx().device(), std::nullopt, std::span(&shape, 1), 64);
  EXPECT_NE(t.detail.find("emulated 16x16x16"), std::string::npos) << t.detail;
  if (ctx().device().caps().timestamp_valid_bits == 0) return;
  EXPECT_TRUE(t.timed) << t.detail;
  EXPECT_GT(t.fragments_ms, 0.0);
  EXPECT_GT(t.tiled_ms, 0.0);
  EXPECT_EQ(t.faster, t.fragments_ms < t.tiled_ms);
  std::cout << t.detail << "\n";
}

TEST_F(FragmentSelfTestOnDevice, RealFragmentsAreRefusedWithoutAShape) {
  for (FragmentApi api : {FragmentApi::Nv, FragmentApi::Khr}) {
    if (!usable_fragment_shapes(ctx().device().caps(), api).empty()) continue;  // this device has them
    const FragmentSelfTest t = run_fragment_self_test(ctx().device(), api, {16, 16, 16});
    EXPECT_FALSE(t.passed);
    EXPECT_EQ(t.detail, "no usable cooperative-matrix shape");
  }
}

}  // namespace
}  // namespace longstream::vk
