#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>

#include "runtime/pipeline.hpp"
#include "runtime/shader_table.hpp"
#include "tests/support/device_fixture.hpp"

namespace longstream::vk {
namespace {

using testing::DeviceTest;

TEST_F(DeviceTest, EveryEmbeddedShaderBuildsAPipeline) {
  ASSERT_GT(shaders::kShaderTableSize, 0u);
  PipelineLibrary library(ctx().device());
  for (size_t i = 0; i < shaders::kShaderTableSize; ++i) {
    const auto& blob = shaders::kShaderTable[i];
    EXPECT_EQ(blob.words[0], 0x07230203u) << blob.name << " is not SPIR-V";
    EXPECT_NE(library.get({blob.name, {}}), VK_NULL_HANDLE) << blob.name;
  }
}

TEST_F(DeviceTest, PipelineCacheIsPersistedUnderXdgCacheHome) {
  auto dir = std::filesystem::path(LONGSTREAM_BINARY_DIR) / "test_tmp" / "xdg_cache";
  std::filesystem::remove_all(dir);
  const char* old = std::getenv("XDG_CACHE_HOME");
  std::string saved = old ? old : "";
  setenv("XDG_CACHE_HOME", dir.c_str(), 1);
  std::string path;
  {
    PipelineLibrary library(ctx().device());
    library.get({"binary", {64, 0}});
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
