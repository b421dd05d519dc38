#pragma once
// Compute pipelines built from the embedded SPIR-V, keyed by shader id and
// specialization constants, kept in a VkPipelineCache persisted under
// $XDG_CACHE_HOME/longstream-vk (or ~/.cache/longstream-vk). Every pipeline shares one
// layout: a 128-byte push-constant block (tensor addresses + sizes) and one descriptor set
// of kTexelBindings uniform texel buffers, which only the kernels that read through texel
// views declare (graph::TexelView; on llvmpipe a texel fetch is an unrolled gather, every
// other load a loop over the lanes: docs/performance.md).
#include <vulkan/vulkan.h>

#include <cstdint>
#include <condition_variable>
#include <cstring>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <vector>

#include "shaders/shader_interface.hpp"

namespace longstream::vk {

class Device;

constexpr uint32_t kPushConstantBytes = shaders::kPushConstantBytes;
constexpr uint32_t kTexelBindings = 2;  // set 0, bindings 0 and 1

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

// The pieces of a pipeline on any logical device (the library's, or a JitWarmup's): the
// texel set's layout, the shared layout over it, a module of the embedded SPIR-V, and the
// key's pipeline.
VkDescriptorSetLayout create_texel_set_layout(VkDevice device);
VkPipelineLayout create_pipeline_layout(VkDevice device, VkDescriptorSetLayout texel_set);
VkShaderModule create_shader_module(VkDevice device, shaders::ShaderId id);
VkPipeline create_compute_pipeline(VkDevice device, VkPipelineCache cache, VkPipelineLayout layout,
                                   VkShaderModule module, const PipelineKey& key);

class JitWarmup;
class TaskPool;

// Thread-safe: get, prepare and prepare_in_background may be called from any thread.
// prepare creates keys on a small pool of workers (Vulkan allows concurrent
// vkCreateComputePipelines on one device and one VkPipelineCache); where asked for
// (jit_warmup_helps) each worker also compiles its keys on its own JitWarmup device, for a
// driver that compiles at first dispatch (runtime/jit_warmup.hpp). A key is created once however many graphs or threads
// ask for it: a get() of a key a worker is creating waits for that worker.
class PipelineLibrary {
 public:
  explicit PipelineLibrary(const Device& device);
  // Drops the background work not started yet, waits for the running, then writes the
  // cache back to disk.
  ~PipelineLibrary();
  PipelineLibrary(const PipelineLibrary&) = delete;
  PipelineLibrary& operator=(const PipelineLibrary&) = delete;

  // The key's pipeline, created now on this thread if no one has or is creating it.
  // Throws DeviceUnsupported for a module the device cannot run, std::logic_error for a
  // malformed key, VulkanError if the driver fails.
  VkPipeline get(const PipelineKey& key);
  // Creates the keys not made yet in parallel and returns when none of them is still being
  // created. Never throws for a key: one that failed is absent, and get() reports why.
  void prepare(const std::vector<PipelineKey>& keys);
  // The same, returning at once: the workers go on while the caller runs (get() waits).
  void prepare_in_background(const std::vector<PipelineKey>& keys);

  VkPipelineLayout layout() const { return layout_; }
  VkDescriptorSetLayout texel_set_layout() const { return texel_set_; }
  const std::string& cache_path() const { return cache_path_; }
  size_t size() const;
  size_t threads() const;
  bool warms_up() const { return warm_up_; }

 private:
  VkShaderModule module(shaders::ShaderId id);
  VkPipeline create(const PipelineKey& key);
  // Queues the keys no one has or is creating yet (each is then in flight).
  void submit(const std::vector<PipelineKey>& keys);
  void build_on_worker(const PipelineKey& key, size_t worker);
  void save_cache();

  const Device& device_;
  VkDescriptorSetLayout texel_set_ = VK_NULL_HANDLE;
  VkPipelineLayout layout_ = VK_NULL_HANDLE;
  VkPipelineCache cache_ = VK_NULL_HANDLE;
  std::string cache_path_;
  const bool warm_up_;

  mutable std::mutex mutex_;  // guards the maps and in_flight_
  std::condition_variable finished_;  // a key left in_flight_
  std::map<shaders::ShaderId, VkShaderModule> modules_;
  std::map<PipelineKey, VkPipeline> pipelines_;
  std::set<PipelineKey> in_flight_;
  // One per worker, made by that worker on its first key and used only by it; declared
  // before pool_ so that the workers are joined (pool_ destroyed) before these go.
  std::vector<std::unique_ptr<JitWarmup>> warmups_;
  std::vector<char> warmup_failed_;  // per worker (not vector<bool>: workers write their own)
  std::unique_ptr<TaskPool> pool_;
};

// Directory for persistent caches; created on demand. Empty if none can be made.
std::string cache_directory();

}  // namespace longstream::vk
