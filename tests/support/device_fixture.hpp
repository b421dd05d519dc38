#pragma once
// One Vulkan context per test process (device creation is slow on lavapipe), with the
// validation layer on. Every test fails if any validation message appeared while it ran.
#include <gtest/gtest.h>

#include <cstdlib>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "runtime/context.hpp"
#include "runtime/cooperative_matrix.hpp"
#include "runtime/instance.hpp"

namespace longstream::testing {

// Validation is on unless LONGSTREAM_VALIDATION=0 (for the device check on a host whose
// layer cannot load, benchmarks/device/check.sh, which then says so in its summary).
inline bool test_validation() {
  const char* v = std::getenv("LONGSTREAM_VALIDATION");
  return !(v && std::string(v) == "0");
}

inline vk::Context& shared_context() {
  static std::unique_ptr<vk::Context> ctx = [] {
    vk::DeviceOptions options;
    options.validation = test_validation();
    auto ctx = std::make_unique<vk::Context>(options);
    // Tests hold the default kernels to f32 bounds, so on a device whose defaults are the
    // tensor-core ones (f16 inputs) they start from the f32 tiled GEMM and attention; the
    // cooperative-matrix tests ask for gemm=coopmat / attention=flash themselves.
    vk::KernelPolicy policy = ctx->device().kernel_policy();
    if (policy.gemm == vk::GemmKernel::CooperativeMatrix) policy.gemm = vk::GemmKernel::SharedTiled;
    if (policy.attention == vk::AttentionKernel::Flash) policy.attention = vk::AttentionKernel::Tiled;
    if (!(policy == ctx->device().kernel_policy())) ctx->device().set_kernel_policy(policy);
    return ctx;
  }();
  return *ctx;
}

// Where f16 storage is unavailable (a device without 16-bit storage buffers or
// shaderFloat16, such as SwiftShader, or the policy's f16=off), a test of f16 weights or
// caches skips, saying why. Use in a test body or SetUp.
#define LONGSTREAM_SKIP_WITHOUT_F16(ctx)                                                      \
  do {                                                                                        \
    if (const std::string why = (ctx).device().fp16_unavailable(); !why.empty()) GTEST_SKIP() \
        << "needs f16 storage: " << why;                                                      \
  } while (0)

// Int8 weights and K/V caches need 8-bit storage buffers (SwiftShader has none).
#define LONGSTREAM_SKIP_WITHOUT_INT8(ctx)                                                                 \
  do {                                                                                                    \
    if (!(ctx).device().caps().storage_buffer_8bit) GTEST_SKIP()                                          \
        << "needs 8-bit storage: " << (ctx).device().caps().name << " lacks storageBuffer8BitAccess"; \
  } while (0)

// Where the device's real cooperative-matrix fragments cannot be used (no
// VK_NV_cooperative_matrix, no usable shape, the start-up self-test failed or was switched
// off), a test of the tensor-core kernels skips, saying why.
#define LONGSTREAM_SKIP_WITHOUT_COOPMAT(ctx)                                                                   \
  do {                                                                                                       \
    if (const std::string why = vk::real_fragments_problem((ctx).device().caps()); !why.empty()) GTEST_SKIP() \
        << "needs cooperative matrices: " << (ctx).device().caps().name << " " << why;                      \
  } while (0)

class DeviceTest : public ::testing::Test {
 protected:
  void SetUp() override { before_ = vk::validation_message_count(); }
  void TearDown() override {
    EXPECT_EQ(vk::validation_message_count(), before_) << "Vulkan validation reported problems (see stderr)";
  }
  vk::Context& ctx() { return shared_context(); }

 private:
  uint64_t before_ = 0;
};

inline std::vector<float> random_values(size_t n, uint32_t seed, float scale = 1.0f) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> dist(0.0f, scale);
  std::vector<float> v(n);
  for (auto& x : v) x = dist(rng);
  return v;
}

}  // namespace longstream::testing
