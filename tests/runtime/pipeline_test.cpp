#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>

#include "runtime/pipeline.hpp"
#include "runtime/shader_table.hpp"
#include "tests/support/device_fixture.hpp"
#include "tests/support/temp_root.hpp"

namespace longstream::vk {
namespace {

using testing::DeviceTest;

TEST_F(DeviceTest, EveryEmbeddedShaderBuildsAPipeline) {
  ASSERT_GT(shaders::kShaderTableSize, 0u);
  PipelineLibrary library(ctx().device());
  for (size_t i = 0; i < shaders::kShaderTableSize; ++i) {
    const auto& blob = shaders::kShaderTable[i];
    EXPECT_EQ(blob.words[0], 0x07230203u) << blob.name << " is not SPIR-V";
    EXPECT_NE(library.get({shaders::ShaderId(i), {}}), VK_NULL_HANDLE) << blob.name;
  }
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
