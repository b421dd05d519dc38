#pragma once
// Compute pipelines built from the embedded SPIR-V, keyed by shader id and
// specialization constants, kept in a VkPipelineCache persisted under
// $XDG_CACHE_HOME/longstream-vk (or ~/.cache/longstream-vk). Every pipeline shares one
// layout: no descriptor sets, a 128-byte push-constant block (tensor addresses + sizes).
#include <vulkan/vulkan.h>

#include <cstdint>
#include <cstring>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "shaders/shader_interface.hpp"

namespace longstream::vk {

class Device;

constexpr uint32_t kPushConstantBytes = shaders::kPushConstantBytes;

struct PipelineKey {
  shaders::ShaderId shader{};
  std::vector<uint32_t> constants;      // the family's Constants struct as 32-bit words (none: GLSL defaults)
  uint32_t required_subgroup_size = 0;  // 0: driver's choice
  // Every subgroup full (VK_PIPELINE_SHADER_STAGE_CREATE_REQUIRE_FULL_SUBGROUPS_BIT), as the
  // cooperative-matrix kernels need; only with a required size (the workgroup size a multiple of it).
  bool full_subgroups = false;
  bool operator<(const PipelineKey& o) const;
};

// The key of shader family S (a struct of shaders/shader_interface.hpp) with its variant
// and specialization constants given by name:
//   pipeline_key<shaders::binary>({}, {.workgroup_size = 256, .OP = 1})
template <class S>
PipelineKey pipeline_key(const typename S::Variant& variant, const typename S::Constants& constants,
                         uint32_t required_subgroup_size = 0, bool full_subgroups = false) {
  static_assert(sizeof(constants) == 4 * S::kConstantCount, "constants are 32-bit words");
  PipelineKey key{S::id(variant), std::vector<uint32_t>(S::kConstantCount), required_subgroup_size,
                  full_subgroups && required_subgroup_size != 0};
  std::memcpy(key.constants.data(), &constants, sizeof(constants));
  return key;
}

// The embedded shader's name (for messages) and the size of its push-constant block.
const char* shader_name(shaders::ShaderId id);
uint32_t shader_push_bytes(shaders::ShaderId id);

struct DeviceCaps;
// The SPIR-V capabilities the embedded module declares (its OpCapability words).
std::vector<uint32_t> shader_capabilities(shaders::ShaderId id);
// Why a device with `caps` (and the features Device enables from them) cannot run the
// module, e.g. "linear_regblock needs Int64 (shaderInt64)"; "" when it can. The pipeline
// library refuses such a module with this message instead of handing it to the driver.
std::string shader_unsupported(const DeviceCaps& caps, shaders::ShaderId id);

class PipelineLibrary {
 public:
  explicit PipelineLibrary(const Device& device);
  ~PipelineLibrary();  // writes the cache back to disk
  PipelineLibrary(const PipelineLibrary&) = delete;
  PipelineLibrary& operator=(const PipelineLibrary&) = delete;

  VkPipeline get(const PipelineKey& key);
  VkPipelineLayout layout() const { return layout_; }
  const std::string& cache_path() const { return cache_path_; }
  size_t size() const { return pipelines_.size(); }

 private:
  VkShaderModule module(shaders::ShaderId id);
  void save_cache();

  const Device& device_;
  VkPipelineLayout layout_ = VK_NULL_HANDLE;
  VkPipelineCache cache_ = VK_NULL_HANDLE;
  std::string cache_path_;
  std::map<shaders::ShaderId, VkShaderModule> modules_;
  std::map<PipelineKey, VkPipeline> pipelines_;
};

// Directory for persistent caches; created on demand. Empty if none can be made.
std::string cache_directory();

}  // namespace longstream::vk
