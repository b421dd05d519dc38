#pragma once
// Compute pipelines built from the embedded SPIR-V, keyed by shader name and
// specialization constants, kept in a VkPipelineCache persisted under
// $XDG_CACHE_HOME/longstream-vk (or ~/.cache/longstream-vk). Every pipeline shares one
// layout: no descriptor sets, a 128-byte push-constant block (tensor addresses + sizes).
#include <vulkan/vulkan.h>

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace longstream::vk {

class Device;

constexpr uint32_t kPushConstantBytes = 128;

struct PipelineKey {
  std::string shader;                // name in the embedded shader table
  std::vector<uint32_t> constants;   // specialization constants 0..n-1 (ints or float bits)
  uint32_t required_subgroup_size = 0;  // 0: driver's choice
  bool operator<(const PipelineKey& o) const;
};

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
  VkShaderModule module(const std::string& name);
  void save_cache();

  const Device& device_;
  VkPipelineLayout layout_ = VK_NULL_HANDLE;
  VkPipelineCache cache_ = VK_NULL_HANDLE;
  std::string cache_path_;
  std::map<std::string, VkShaderModule> modules_;
  std::map<PipelineKey, VkPipeline> pipelines_;
};

// Directory for persistent caches; created on demand. Empty if none can be made.
std::string cache_directory();

}  // namespace longstream::vk
