#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <string_view>

#include "runtime/pipeline.hpp"
#include "runtime/device_info.hpp"
#include "runtime/shader_table.hpp"
#include "runtime/vk_error.hpp"
#include "shaders/shader_interface.hpp"
#include "tests/support/device_fixture.hpp"
#include "tests/support/temp_root.hpp"

namespace longstream::vk {
namespace {

using testing::DeviceTest;

// Every module the device can run builds a pipeline; the others (f16 storage or int64
// variants on a device without them, e.g. SwiftShader; the KHR variants a build without the
// KHR compiler left empty) are refused with the reason before the driver sees them.
TEST_F(DeviceTest, EveryEmbeddedShaderBuildsAPipeline) {
  ASSERT_GT(shaders::kShaderTableSize, 0u);
  PipelineLibrary library(ctx().device());
  size_t refused = 0;
  for (size_t i = 0; i < shaders::kShaderTableSize; ++i) {
    const auto& blob = shaders::kShaderTable[i];
    const std::string_view name = blob.name;
    const bool khr = name.ends_with("_khr") || name.find("_khr_") != std::string_view::npos;
    if (khr && !shaders::kKhrModulesBuilt) {
      EXPECT_EQ(blob.word_count, 0u) << blob.name;
      EXPECT_NE(shader_unsupported(ctx().device().caps(), shaders::ShaderId(i)).find("this build left it out"),
                std::string::npos);
      ++refused;
      continue;
    }
    EXPECT_EQ(blob.words[0], 0x07230203u) << blob.name << " is not SPIR-V";
    if (const std::string why = shader_unsupported(ctx().device().caps(), shaders::ShaderId(i)); !why.empty()) {
      ++refused;
      EXPECT_THROW(library.get({shaders::ShaderId(i), {}}), DeviceUnsupported) << why;
      continue;
    }
    EXPECT_NE(library.get({shaders::ShaderId(i), {}}), VK_NULL_HANDLE) << blob.name;
  }
  std::printf("  %zu of %zu modules built, %zu refused (capabilities %s lacks)\n", shaders::kShaderTableSize - refused,
              size_t(shaders::kShaderTableSize), refused, ctx().device().caps().name.c_str());
}

// Addresses are uvec2 everywhere: only the int64 variants of the 64-bit-load kernels (and of
// the start-up probe of their loads, whose texel variant loads none) declare Int64, so a
// device without shaderInt64 runs every family.
TEST(ShaderInterface, OnlyTheInt64VariantsDeclareInt64) {
  constexpr uint32_t kInt64 = 11;
  for (size_t i = 0; i < shaders::kShaderTableSize; ++i) {
    const std::string name = shaders::kShaderTable[i].name;
    const auto caps = shader_capabilities(shaders::ShaderId(i));
    const bool int64 = std::find(caps.begin(), caps.end(), kInt64) != caps.end();
    const bool int64_variant = (name.rfind("linear_regblock", 0) == 0 || name.rfind("attention_lanes", 0) == 0 ||
                                (name.rfind("load_probe", 0) == 0 && name.find("texel") == std::string::npos)) &&
                               name.find("noint64") == std::string::npos;
    EXPECT_EQ(int64, int64_variant) << name;
  }
  DeviceCaps no_int64;
  no_int64.name = "no-int64";
  no_int64.subgroup_in_compute = true;
  no_int64.subgroup_ops = VK_SUBGROUP_FEATURE_BASIC_BIT | VK_SUBGROUP_FEATURE_SHUFFLE_BIT;
  EXPECT_EQ(shader_unsupported(no_int64, shaders::linear_regblock::id()), "linear_regblock needs Int64 (shaderInt64)");
  EXPECT_EQ(shader_unsupported(no_int64, shaders::linear_regblock::id({.noint64 = true})), "");
  EXPECT_NE(shader_unsupported(no_int64, shaders::ring_write::id({.f16 = true})).find("StorageBuffer16BitAccess"),
            std::string::npos);
}

// The generated table follows the ShaderId enumeration, variants included.
TEST(ShaderInterface, IdsNameTheirVariants) {
  EXPECT_STREQ(shader_name(shaders::attention_tiled::id({.nosg = true, .f16kv = true})), "attention_tiled_nosg_f16kv");
  EXPECT_STREQ(shader_name(shaders::linear_regblock::id({.f16w = true})), "linear_regblock_f16w");
  EXPECT_STREQ(shader_name(shaders::linear_regblock::id({.nosg = true})), "linear_regblock_nosg");
  EXPECT_STREQ(shader_name(shaders::binary::id()), "binary");
  EXPECT_EQ(shader_push_bytes(shaders::binary::id()), sizeof(shaders::binary::Push));
  // Specialization constants by name land on their constant ids (linear_common.glsl's
  // OUT_MODE is id 10; id 7 of linear_regblock is unused).
  EXPECT_EQ(shaders::linear_regblock::kConstantIds[shaders::linear_regblock::kConstantCount - 1], 10u);
  auto key = pipeline_key<shaders::linear_regblock>({}, {.workgroup_size = 64, .OUT_MODE = 1});
  ASSERT_EQ(key.constants.size(), shaders::linear_regblock::kConstantCount);
  EXPECT_EQ(key.constants.front(), 64u);
  EXPECT_EQ(key.constants.back(), 1u);
}

TEST_F(DeviceTest, AKeyWithTheWrongNumberOfConstantsIsRefused) {
  PipelineLibrary library(ctx().device());
  EXPECT_THROW(library.get({shaders::binary::id(), {64, 0, 7}}), std::logic_error);
}

TEST_F(DeviceTest, PipelineCacheIsPersistedUnderXdgCacheHome) {
  auto dir = longstream::testing::test_tmp_root() / "xdg_cache";
  std::filesystem::remove_all(dir);
  const char* old = std::getenv("XDG_CACHE_HOME");
  std::string saved = old ? old : "";
  setenv("XDG_CACHE_HOME", dir.c_str(), 1);
  std::string path;
  {
    PipelineLibrary library(ctx().device());
    library.get(pipeline_key<shaders::binary>({}, {.workgroup_size = 64, .OP = 0}));
    path = library.cache_path();
  }
  if (old) setenv("XDG_CACHE_HOME", saved.c_str(), 1);
  else unsetenv("XDG_CACHE_HOME");
  EXPECT_EQ(std::filesystem::path(path).parent_path(), dir / "longstream-vk");
  ASSERT_TRUE(std::filesystem::exists(path));
  EXPECT_GT(std::filesystem::file_size(path), 0u);
}

}  // namespace
}  // namespace longstream::vk
