// Cooperative-matrix fragments: the shape chosen from what a device reports (fake caps),
// and the fragment self-test (shaders/coopmat_selftest.comp) of the emulated primitives on
// this device against the host reference. The real primitives need a GPU with
// VK_NV_cooperative_matrix; here only their refusal is tested.
#include <gtest/gtest.h>

#include <iostream>

#include "runtime/cooperative_matrix.hpp"
#include "tests/support/device_fixture.hpp"

namespace longstream::vk {
namespace {

CooperativeMatrixShape nv_shape(uint32_t m, uint32_t n, uint32_t k, const char* a = "f16", const char* c = "f32") {
  return {m, n, k, a, a, c, c, "subgroup", false, "NV"};
}

DeviceCaps nv_gpu() {
  DeviceCaps c;
  c.name = "NVIDIA H100";
  c.nv_cooperative_matrix = c.vulkan_memory_model = true;
  c.shader_float16 = c.storage_buffer_16bit = true;
  c.cooperative_matrix_shapes = {nv_shape(16, 8, 16), nv_shape(16, 16, 16, "f16", "f16"), nv_shape(16, 16, 16),
                                 nv_shape(8, 8, 32, "s8", "s32")};
  return c;
}

TEST(FragmentShape, PrefersSixteenCubedAmongTheUsableShapes) {
  EXPECT_EQ(usable_fragment_shape(nv_gpu()), (FragmentShape{16, 16, 16}));
  DeviceCaps c = nv_gpu();
  c.cooperative_matrix_shapes = {nv_shape(16, 16, 16, "f16", "f16"), nv_shape(16, 8, 16), nv_shape(32, 8, 16)};
  EXPECT_EQ(usable_fragment_shape(c), (FragmentShape{16, 8, 16}));  // the driver's first usable one
  c.cooperative_matrix_shapes = {nv_shape(16, 16, 16, "f16", "f16"), nv_shape(12, 16, 16), nv_shape(16, 64, 16)};
  EXPECT_FALSE(usable_fragment_shape(c));  // f16 accumulators, sides not multiples of 8 or over 32
  c = nv_gpu();
  c.nv_cooperative_matrix = false;  // shapes from VK_KHR_cooperative_matrix only: not compiled here
  EXPECT_FALSE(usable_fragment_shape(c));
}

TEST(FragmentShape, RealFragmentsNeedTheExtensionAShapeAndThePassedSelfTest) {
  DeviceCaps c = nv_gpu();
  EXPECT_NE(real_fragments_problem(c).find("self-test"), std::string::npos);
  c.cooperative_matrix_self_test = FragmentSelfTestState::Failed;
  c.cooperative_matrix_self_test_detail = "16x16x16 NV: FAILED";
  EXPECT_NE(real_fragments_problem(c).find("failed the cooperative-matrix self-test (16x16x16 NV: FAILED)"), std::string::npos);
  c.cooperative_matrix_self_test = FragmentSelfTestState::Passed;
  EXPECT_EQ(real_fragments_problem(c), "");
  c.shader_float16 = false;
  EXPECT_NE(real_fragments_problem(c).find("shaderFloat16"), std::string::npos);
  c.shader_float16 = true;
  c.vulkan_memory_model = false;
  EXPECT_NE(real_fragments_problem(c).find("vulkanMemoryModel"), std::string::npos);
  c = nv_gpu();
  c.nv_cooperative_matrix = false;
  EXPECT_NE(real_fragments_problem(c).find("lacks VK_NV_cooperative_matrix"), std::string::npos);
}

class FragmentSelfTestOnDevice : public testing::DeviceTest {};

TEST_F(FragmentSelfTestOnDevice, EmulatedFragmentsMatchTheHostReference) {
  LONGSTREAM_SKIP_WITHOUT_F16(ctx());
  const auto& caps = ctx().device().caps();
  if (!(caps.subgroup_ops & VK_SUBGROUP_FEATURE_SHUFFLE_BIT)) GTEST_SKIP() << "needs subgroup shuffles";
  const FragmentSelfTest t = run_fragment_self_test(ctx().device(), true);
  EXPECT_TRUE(t.passed) << t.detail;
  EXPECT_LT(t.max_error, 1.0) << t.detail;
  EXPECT_NE(t.detail.find("16x16x16 emulated"), std::string::npos) << t.detail;
  std::cout << t.detail << "\n";
}

TEST_F(FragmentSelfTestOnDevice, RealFragmentsAreRefusedWithoutAShape) {
  if (usable_fragment_shape(ctx().device().caps())) GTEST_SKIP() << "this device has cooperative matrices";
  const FragmentSelfTest t = run_fragment_self_test(ctx().device(), false);
  EXPECT_FALSE(t.passed);
  EXPECT_EQ(t.detail, "no usable cooperative-matrix shape");
}

}  // namespace
}  // namespace longstream::vk
