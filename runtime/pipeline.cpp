#include "runtime/pipeline.hpp"

#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <tuple>

#include "runtime/device.hpp"
#include "runtime/jit_warmup.hpp"
#include "runtime/shader_table.hpp"
#include "runtime/task_pool.hpp"
#include "runtime/vk_error.hpp"

namespace longstream::vk {

namespace {

const shaders::ShaderBlob& blob_of(shaders::ShaderId id) {
  const auto i = static_cast<size_t>(id);
  if (i >= shaders::kShaderTableSize) throw std::logic_error("internal: shader id " + std::to_string(i) + " out of range");
  return shaders::kShaderTable[i];
}

}  // namespace

bool PipelineKey::operator<(const PipelineKey& o) const {
  return std::tie(shader, constants, required_subgroup_size, full_subgroups) <
         std::tie(o.shader, o.constants, o.required_subgroup_size, o.full_subgroups);
}

std::string cache_directory() {
  std::filesystem::path base;
  if (const char* xdg = std::getenv("XDG_CACHE_HOME"); xdg && *xdg) base = xdg;
  else if (const char* home = std::getenv("HOME"); home && *home) base = std::filesystem::path(home) / ".cache";
  else return "";
  std::error_code ec;
  auto dir = base / "longstream-vk";
  std::filesystem::create_directories(dir, ec);
  return ec ? "" : dir.string();
}

VkDescriptorSetLayout create_texel_set_layout(VkDevice device) {
  VkDescriptorSetLayoutBinding bindings[kTexelBindings];
  for (uint32_t b = 0; b < kTexelBindings; ++b)
    bindings[b] = {b, VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER, 1, VK_SHADER_STAGE_COMPUTE_BIT, nullptr};
  VkDescriptorSetLayoutCreateInfo ci{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO};
  ci.bindingCount = kTexelBindings;
  ci.pBindings = bindings;
  VkDescriptorSetLayout layout = VK_NULL_HANDLE;
  check(vkCreateDescriptorSetLayout(device, &ci, nullptr, &layout), "vkCreateDescriptorSetLayout");
  return layout;
}

VkPipelineLayout create_pipeline_layout(VkDevice device, VkDescriptorSetLayout texel_set) {
  VkPushConstantRange range{VK_SHADER_STAGE_COMPUTE_BIT, 0, kPushConstantBytes};
  VkPipelineLayoutCreateInfo li{VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
  li.setLayoutCount = 1;
  li.pSetLayouts = &texel_set;
  li.pushConstantRangeCount = 1;
  li.pPushConstantRanges = &range;
  VkPipelineLayout layout = VK_NULL_HANDLE;
  check(vkCreatePipelineLayout(device, &li, nullptr, &layout), "vkCreatePipelineLayout");
  return layout;
}

PipelineLibrary::PipelineLibrary(const Device& device)
    : device_(device), warm_up_(jit_warmup_helps(device.caps())) {
  if (device.caps().max_push_constants < kPushConstantBytes)
    throw DeviceUnsupported(device.caps().name + " offers fewer than 128 push-constant bytes");
  texel_set_ = create_texel_set_layout(device.handle());
  layout_ = create_pipeline_layout(device.handle(), texel_set_);

  // The cache file is per device and driver; the driver validates the header itself.
  std::vector<char> initial;
  if (std::string dir = cache_directory(); !dir.empty()) {
    std::ostringstream name;
    name << "pipelines_" << std::hex << device.caps().vendor_id << "_" << device.caps().device_id << "_"
         << std::dec << device.caps().api_version << ".bin";
    cache_path_ = (std::filesystem::path(dir) / name.str()).string();
    std::ifstream in(cache_path_, std::ios::binary);
    if (in) initial.assign(std::istreambuf_iterator<char>(in), {});
  }
  VkPipelineCacheCreateInfo ci{VK_STRUCTURE_TYPE_PIPELINE_CACHE_CREATE_INFO};
  ci.initialDataSize = initial.size();
  ci.pInitialData = initial.empty() ? nullptr : initial.data();
  if (vkCreatePipelineCache(device.handle(), &ci, nullptr, &cache_) != VK_SUCCESS) {
    ci.initialDataSize = 0;  // a stale or corrupt cache file is simply ignored
    ci.pInitialData = nullptr;
    check(vkCreatePipelineCache(device.handle(), &ci, nullptr, &cache_), "vkCreatePipelineCache");
  }
  pool_ = std::make_unique<TaskPool>(pipeline_thread_count());
  warmups_.resize(pool_->size());
  warmup_failed_.assign(pool_->size(), 0);
}

PipelineLibrary::~PipelineLibrary() {
  pool_.reset();  // no worker touches the maps after this
  warmups_.clear();
  save_cache();
  for (auto& [k, p] : pipelines_) vkDestroyPipeline(device_.handle(), p, nullptr);
  for (auto& [k, m] : modules_) vkDestroyShaderModule(device_.handle(), m, nullptr);
  vkDestroyPipelineCache(device_.handle(), cache_, nullptr);
  vkDestroyPipelineLayout(device_.handle(), layout_, nullptr);
  vkDestroyDescriptorSetLayout(device_.handle(), texel_set_, nullptr);
}

void PipelineLibrary::save_cache() {
  if (cache_path_.empty() || pipelines_.empty()) return;
  size_t size = 0;
  if (vkGetPipelineCacheData(device_.handle(), cache_, &size, nullptr) != VK_SUCCESS || size == 0) return;
  std::vector<char> data(size);
  if (vkGetPipelineCacheData(device_.handle(), cache_, &size, data.data()) != VK_SUCCESS) return;
  std::string tmp = cache_path_ + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary);
    if (!out.write(data.data(), static_cast<std::streamsize>(size))) return;
  }
  std::error_code ec;
  std::filesystem::rename(tmp, cache_path_, ec);
}

const char* shader_name(shaders::ShaderId id) { return blob_of(id).name; }
uint32_t shader_push_bytes(shaders::ShaderId id) { return blob_of(id).push_bytes; }

std::vector<uint32_t> shader_capabilities(shaders::ShaderId id) {
  const auto& blob = blob_of(id);
  std::vector<uint32_t> caps;
  // After the 5-word header every OpCapability (opcode 17, 2 words) comes first.
  for (size_t at = 5; at + 1 < blob.word_count && blob.words[at] == ((2u << 16) | 17u); at += 2)
    caps.push_back(blob.words[at + 1]);
  return caps;
}

std::string shader_unsupported(const DeviceCaps& caps, shaders::ShaderId id) {
  auto need = [&](const char* what) { return std::string(shader_name(id)) + " needs " + what; };
  if (blob_of(id).word_count == 0) return need("a glslang >= 13 at build time (-DLONGSTREAM_GLSLANG_KHR); this build left it out");
  for (uint32_t c : shader_capabilities(id)) {
    switch (c) {
      case 9: if (!caps.shader_float16) return need("Float16 (shaderFloat16)"); break;
      case 11: if (!caps.shader_int64) return need("Int64 (shaderInt64)"); break;
      case 22: return need("Int16 (shaderInt16, never enabled)");
      case 39: return need("Int8 (shaderInt8, never enabled)");
      case 4433: if (!caps.storage_buffer_16bit) return need("StorageBuffer16BitAccess (16-bit storage buffers)"); break;
      case 4448: if (!caps.storage_buffer_8bit) return need("StorageBuffer8BitAccess (8-bit storage buffers)"); break;
      case 61:  // GroupNonUniform
        if (!caps.subgroup_in_compute || !(caps.subgroup_ops & VK_SUBGROUP_FEATURE_BASIC_BIT))
          return need("subgroup operations in compute shaders");
        break;
      case 63:
        if (!(caps.subgroup_ops & VK_SUBGROUP_FEATURE_ARITHMETIC_BIT)) return need("subgroup arithmetic");
        break;
      case 65:
        if (!(caps.subgroup_ops & VK_SUBGROUP_FEATURE_SHUFFLE_BIT)) return need("subgroup shuffles");
        break;
      // Enabled by a Device only where the real cooperative-matrix fragments may be used.
      case 5345:
        if (!caps.nv_fragments.enabled && !caps.khr_fragments.enabled)
          return need("VulkanMemoryModel (enabled only with a cooperative-matrix extension)");
        break;
      case 5357:
        if (!caps.nv_fragments.enabled) return need("CooperativeMatrixNV (VK_NV_cooperative_matrix, enabled)");
        break;
      case 6022:
        if (!caps.khr_fragments.enabled) return need("CooperativeMatrixKHR (VK_KHR_cooperative_matrix, enabled)");
        break;
      default: break;
    }
  }
  return "";
}

VkShaderModule create_shader_module(VkDevice device, shaders::ShaderId id) {
  const auto& blob = blob_of(id);
  VkShaderModuleCreateInfo mi{VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO};
  mi.codeSize = blob.word_count * 4;
  mi.pCode = blob.words;
  VkShaderModule m = VK_NULL_HANDLE;
  check(vkCreateShaderModule(device, &mi, nullptr, &m), (std::string("vkCreateShaderModule ") + blob.name).c_str());
  return m;
}

VkPipeline create_compute_pipeline(VkDevice device, VkPipelineCache cache, VkPipelineLayout layout,
                                   VkShaderModule module, const PipelineKey& key) {
  const auto& blob = blob_of(key.shader);
  if (!key.constants.empty() && key.constants.size() != blob.constant_count)
    throw std::logic_error(std::string("internal: ") + blob.name + " takes " + std::to_string(blob.constant_count) +
                           " specialization constants, got " + std::to_string(key.constants.size()));
  std::vector<VkSpecializationMapEntry> entries(key.constants.size());
  for (uint32_t i = 0; i < entries.size(); ++i) entries[i] = {blob.constant_ids[i], i * 4, 4};
  VkSpecializationInfo spec{static_cast<uint32_t>(entries.size()), entries.data(), key.constants.size() * 4,
                            key.constants.data()};
  VkPipelineShaderStageRequiredSubgroupSizeCreateInfo sg{
      VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_REQUIRED_SUBGROUP_SIZE_CREATE_INFO};
  sg.requiredSubgroupSize = key.required_subgroup_size;
  VkComputePipelineCreateInfo pi{VK_STRUCTURE_TYPE_COMPUTE_PIPELINE_CREATE_INFO};
  pi.stage.sType = VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO;
  pi.stage.stage = VK_SHADER_STAGE_COMPUTE_BIT;
  pi.stage.module = module;
  pi.stage.pName = "main";
  pi.stage.pSpecializationInfo = entries.empty() ? nullptr : &spec;
  if (key.required_subgroup_size) pi.stage.pNext = &sg;
  if (key.full_subgroups) pi.stage.flags |= VK_PIPELINE_SHADER_STAGE_CREATE_REQUIRE_FULL_SUBGROUPS_BIT;
  pi.layout = layout;
  VkPipeline p = VK_NULL_HANDLE;
  check(vkCreateComputePipelines(device, cache, 1, &pi, nullptr, &p),
        (std::string("vkCreateComputePipelines ") + blob.name).c_str());
  return p;
}

VkShaderModule PipelineLibrary::module(shaders::ShaderId id) {
  std::lock_guard lock(mutex_);  // module creation is quick: the SPIR-V is only copied
  if (auto it = modules_.find(id); it != modules_.end()) return it->second;
  const VkShaderModule m = create_shader_module(device_.handle(), id);
  modules_[id] = m;
  return m;
}

VkPipeline PipelineLibrary::create(const PipelineKey& key) {
  if (std::string why = shader_unsupported(device_.caps(), key.shader); !why.empty())
    throw DeviceUnsupported(why + ", which " + device_.caps().name + " lacks");
  return create_compute_pipeline(device_.handle(), cache_, layout_, module(key.shader), key);
}

VkPipeline PipelineLibrary::get(const PipelineKey& key) {
  std::unique_lock lock(mutex_);
  for (;;) {
    if (auto it = pipelines_.find(key); it != pipelines_.end()) return it->second;
    if (!in_flight_.count(key)) break;
    finished_.wait(lock);  // a worker is creating it; if it failed, create it here (and throw)
  }
  in_flight_.insert(key);
  lock.unlock();
  VkPipeline p = VK_NULL_HANDLE;
  try {
    p = create(key);
  } catch (...) {
    lock.lock();
    in_flight_.erase(key);
    finished_.notify_all();
    throw;
  }
  lock.lock();
  in_flight_.erase(key);
  pipelines_[key] = p;
  finished_.notify_all();
  return p;
}

void PipelineLibrary::submit(const std::vector<PipelineKey>& keys) {
  std::vector<PipelineKey> todo;
  {
    std::lock_guard lock(mutex_);
    for (const auto& k : keys)
      if (!pipelines_.count(k) && in_flight_.insert(k).second) todo.push_back(k);
  }
  for (auto& k : todo) pool_->submit([this, k](size_t worker) { build_on_worker(k, worker); });
}

void PipelineLibrary::build_on_worker(const PipelineKey& key, size_t worker) {
  VkPipeline p = VK_NULL_HANDLE;
  try {
    if (warm_up_ && !warmup_failed_[worker] && shader_unsupported(device_.caps(), key.shader).empty()) {
      try {
        if (!warmups_[worker]) warmups_[worker] = std::make_unique<JitWarmup>(device_);
        warmups_[worker]->compile(key);
      } catch (const std::exception&) {
        // Only slower: the device compiles at its first dispatch instead. A malformed key
        // fails again just below, and get() reports it.
        if (!warmups_[worker]) warmup_failed_[worker] = 1;
      }
    }
    p = create(key);
  } catch (const std::exception&) {
    // Left absent: get() creates it again on the caller's thread and throws there.
  }
  std::lock_guard lock(mutex_);
  in_flight_.erase(key);
  if (p) pipelines_[key] = p;
  finished_.notify_all();
}

void PipelineLibrary::prepare(const std::vector<PipelineKey>& keys) {
  // One key alone gains nothing from a worker: nothing runs beside it, and its warm-up
  // would race Mesa's asynchronous cache write with the first dispatch that follows at once
  // (op tests: one to three keys a graph). It is made here, as get() would.
  if (keys.size() == 1) {
    try {
      get(keys.front());
    } catch (const std::exception&) {
      // As for a worker's key: get() reports it again when the caller asks for it.
    }
    return;
  }
  submit(keys);
  std::unique_lock lock(mutex_);
  finished_.wait(lock, [&] {
    for (const auto& k : keys)
      if (in_flight_.count(k)) return false;
    return true;
  });
}

void PipelineLibrary::prepare_in_background(const std::vector<PipelineKey>& keys) { submit(keys); }

size_t PipelineLibrary::size() const {
  std::lock_guard lock(mutex_);
  return pipelines_.size();
}

size_t PipelineLibrary::threads() const { return pool_->size(); }

}  // namespace longstream::vk
