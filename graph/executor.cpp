#include "graph/executor.hpp"

#include <algorithm>
#include <cstring>
#include <stdexcept>

#include "numeric/float16.hpp"
#include "runtime/device.hpp"
#include "runtime/instance.hpp"
#include "runtime/vk_error.hpp"

namespace longstream::graph {
namespace {

struct Range {
  uint64_t begin, end;
  bool overlaps(const Range& o) const { return begin < o.end && o.begin < end; }
};

bool any_overlap(const Range& r, const std::vector<Range>& set) {
  return std::any_of(set.begin(), set.end(), [&](const Range& o) { return r.overlaps(o); });
}

}  // namespace

CompiledGraph::CompiledGraph(vk::Context& ctx, Graph graph, ExecutorOptions options)
    : ctx_(ctx), graph_(std::move(graph)), options_(options), commands_(ctx.device()) {
  options_.timestamps = options_.timestamps || vk::env_flag("LONGSTREAM_TIMINGS");
  plan_ = plan_memory(graph_);
  if (plan_.total_bytes) activations_ = ctx_.device_memory().allocate(plan_.total_bytes);
  const auto& storages = graph_.storages();
  for (uint32_t s = 0; s < storages.size(); ++s) {
    const Storage& st = storages[s];
    if (st.kind == StorageKind::Input) {
      device_inputs_[s] = ctx_.device_memory().allocate(st.bytes);
      staging_in_[s] = ctx_.upload_memory().allocate(st.bytes);
      std::memset(staging_in_[s].slice().mapped, 0, st.bytes);
    } else if (st.kind == StorageKind::Params) {
      params_[s] = ctx_.upload_memory().allocate(st.bytes, 16);
      std::memset(params_[s].slice().mapped, 0, st.bytes);
      if (!st.initial.empty()) std::memcpy(params_[s].slice().mapped, st.initial.data(), st.initial.size());
    }
    if (st.is_output) staging_out_[s] = ctx_.readback_memory().allocate(st.bytes);
  }
  if (options_.pipelines_in_background) {
    ctx_.pipelines().prepare_in_background(pipeline_keys());
  } else {
    ctx_.pipelines().prepare(pipeline_keys());
    resolve_pipelines_and_record();
  }
}

// run() waits for the device, so no recording that uses the sets is in flight here.
CompiledGraph::~CompiledGraph() { release_texel_sets(); }

void CompiledGraph::release_texel_sets() {
  const VkDevice dev = ctx_.device().handle();
  for (VkBufferView v : texel_views_) vkDestroyBufferView(dev, v, nullptr);
  texel_views_.clear();
  if (texel_pool_) vkDestroyDescriptorPool(dev, texel_pool_, nullptr);
  texel_pool_ = VK_NULL_HANDLE;
  texel_sets_.clear();
}

void CompiledGraph::make_texel_sets() {
  const auto& nodes = graph_.nodes();
  texel_sets_.assign(nodes.size(), VK_NULL_HANDLE);
  uint32_t sets = 0;
  for (const auto& n : nodes) sets += n.texels.empty() ? 0 : 1;
  if (!sets) return;
  const VkDevice dev = ctx_.device().handle();
  VkDescriptorPoolSize size{VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER, sets * vk::kTexelBindings};
  VkDescriptorPoolCreateInfo pi{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
  pi.maxSets = sets;
  pi.poolSizeCount = 1;
  pi.pPoolSizes = &size;
  vk::check(vkCreateDescriptorPool(dev, &pi, nullptr, &texel_pool_), "vkCreateDescriptorPool");
  const VkDescriptorSetLayout set_layout = ctx_.pipelines().texel_set_layout();
  for (size_t i = 0; i < nodes.size(); ++i) {
    if (nodes[i].texels.empty()) continue;
    VkDescriptorSetAllocateInfo ai{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO};
    ai.descriptorPool = texel_pool_;
    ai.descriptorSetCount = 1;
    ai.pSetLayouts = &set_layout;
    vk::check(vkAllocateDescriptorSets(dev, &ai, &texel_sets_[i]), "vkAllocateDescriptorSets");
    // Every binding gets a view (a kernel may declare both); unused ones repeat the first.
    VkBufferView views[vk::kTexelBindings];
    for (uint32_t b = 0; b < vk::kTexelBindings; ++b) {
      const TexelView& tv = nodes[i].texels[std::min<size_t>(b, nodes[i].texels.size() - 1)];
      const Placement p = placement_of(tv.tensor.storage);
      VkBufferViewCreateInfo vi{VK_STRUCTURE_TYPE_BUFFER_VIEW_CREATE_INFO};
      vi.buffer = p.slice.buffer;
      vi.format = tv.format;
      vi.offset = p.slice.offset + p.offset + tv.tensor.offset;
      vi.range = tv.tensor.bytes();
      vk::check(vkCreateBufferView(dev, &vi, nullptr, &views[b]), "vkCreateBufferView");
      texel_views_.push_back(views[b]);
    }
    VkWriteDescriptorSet w{VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
    w.dstSet = texel_sets_[i];
    w.dstBinding = 0;
    w.descriptorCount = vk::kTexelBindings;
    w.descriptorType = VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER;
    w.pTexelBufferView = views;
    vkUpdateDescriptorSets(dev, 1, &w, 0, nullptr);
  }
}

std::vector<vk::PipelineKey> CompiledGraph::pipeline_keys() const {
  std::vector<vk::PipelineKey> keys;
  for (const auto& node : graph_.nodes()) keys.push_back(node.pipeline);
  std::sort(keys.begin(), keys.end());
  keys.erase(std::unique(keys.begin(), keys.end(), [](const auto& a, const auto& b) { return !(a < b) && !(b < a); }),
             keys.end());
  return keys;
}

// In node order, so that a key the device cannot run fails with the same message as when
// pipelines were made one by one.
void CompiledGraph::resolve_pipelines_and_record() {
  pipelines_.clear();
  for (const auto& node : graph_.nodes()) pipelines_.push_back(ctx_.pipelines().get(node.pipeline));
  record();
}

CompiledGraph::Placement CompiledGraph::placement_of(uint32_t storage) const {
  const Storage& st = graph_.storages().at(storage);
  switch (st.kind) {
    case StorageKind::Transient:
      if (plan_.offsets[storage] == MemoryPlan::kUnplaced) throw std::logic_error("unplanned tensor");
      return {activations_.slice(), plan_.offsets[storage]};
    case StorageKind::Input: return {device_inputs_.at(storage).slice(), 0};
    case StorageKind::External: return {st.external->slice(), 0};
    case StorageKind::Params: return {params_.at(storage).slice(), 0};
  }
  throw std::logic_error("unknown storage kind");
}

uint64_t CompiledGraph::address_of(const Tensor& t) const {
  const Placement p = placement_of(t.storage);
  return p.slice.address + p.offset + t.offset;
}

void CompiledGraph::record() {
  const auto& nodes = graph_.nodes();
  if (texel_sets_.size() != nodes.size()) make_texel_sets();
  const auto& storages = graph_.storages();
  commands_.begin(options_.timestamps ? static_cast<uint32_t>(nodes.size() + 1) : 0);
  for (const auto& [s, staging] : staging_in_)
    commands_.copy(staging.slice(), 0, device_inputs_.at(s).slice(), 0, storages[s].bytes);
  commands_.barrier();
  barriers_ = 1;
  commands_.timestamp(0);
  std::vector<Range> written, read;
  auto range = [&](const Tensor& t) { uint64_t a = address_of(t); return Range{a, a + t.bytes()}; };
  for (size_t i = 0; i < nodes.size(); ++i) {
    const Node& node = nodes[i];
    bool hazard = false;
    for (const auto& t : node.reads) hazard = hazard || any_overlap(range(t), written);
    for (const auto& t : node.writes) hazard = hazard || any_overlap(range(t), written) || any_overlap(range(t), read);
    if (hazard) {
      commands_.barrier();
      ++barriers_;
      written.clear();
      read.clear();
    }
    for (const auto& t : node.reads) read.push_back(range(t));
    for (const auto& t : node.writes) written.push_back(range(t));
    // The address slots hold indices into node.addresses (checked by Graph::add).
    uint8_t push[vk::kPushConstantBytes] = {};
    std::memcpy(push, node.push.data(), node.push.size());
    for (uint32_t slot = 0; slot < node.address_slots; ++slot) {
      shaders::Address ref;
      std::memcpy(&ref, push + 8 * slot, sizeof ref);
      // The shader reads the address as a uvec2: low word, then high word.
      const uint64_t a = address_of(node.addresses[ref.tensor]);
      const uint32_t words[2] = {static_cast<uint32_t>(a), static_cast<uint32_t>(a >> 32)};
      std::memcpy(push + 8 * slot, words, sizeof words);
    }
    const size_t at = node.push.size();
    if (texel_sets_[i]) commands_.bind_set(ctx_.pipelines().layout(), texel_sets_[i]);
    commands_.dispatch(pipelines_[i], ctx_.pipelines().layout(), push, static_cast<uint32_t>((at + 3) / 4 * 4),
                       node.groups[0], node.groups[1], node.groups[2]);
    commands_.timestamp(static_cast<uint32_t>(i + 1));
  }
  commands_.barrier();
  for (const auto& [s, staging] : staging_out_) {
    const Placement src = placement_of(s);
    commands_.copy(src.slice, src.offset, staging.slice(), 0, storages[s].bytes);
  }
  commands_.end();
}

void CompiledGraph::set_input(const Tensor& input, std::span<const float> values) {
  const Storage& st = graph_.storages().at(input.storage);
  if (st.kind != StorageKind::Input) throw std::logic_error("set_input on a non-input tensor");
  if (static_cast<int64_t>(values.size()) != input.numel())
    throw std::invalid_argument("input '" + st.name + "' " + input.shape.str() + " given " +
                                std::to_string(values.size()) + " values");
  uint8_t* dst = staging_in_.at(input.storage).slice().mapped + input.offset;
  if (input.dtype == DType::F32) {
    std::memcpy(dst, values.data(), values.size() * 4);
  } else {
    auto* h = reinterpret_cast<uint16_t*>(dst);
    for (size_t i = 0; i < values.size(); ++i) h[i] = numeric::float_to_half(values[i]);
  }
}

void CompiledGraph::set_params(const Tensor& params, const void* data, size_t bytes) {
  const Storage& st = graph_.storages().at(params.storage);
  if (st.kind != StorageKind::Params || bytes + params.offset > st.bytes)
    throw std::logic_error("set_params: not a params block or too many bytes");
  std::memcpy(params_.at(params.storage).slice().mapped + params.offset, data, bytes);
}

void CompiledGraph::run() {
  if (!commands_.recorded()) resolve_pipelines_and_record();
  commands_.submit_and_wait();
  timings_.clear();
  last_gpu_ms_ = 0;
  if (!options_.timestamps) return;
  auto ts = commands_.timestamps_ns();
  if (ts.size() != graph_.nodes().size() + 1) return;
  for (size_t i = 0; i < graph_.nodes().size(); ++i)
    timings_.push_back({graph_.nodes()[i].label, (ts[i + 1] - ts[i]) * 1e-6});
  last_gpu_ms_ = (ts.back() - ts.front()) * 1e-6;
}

std::vector<float> CompiledGraph::read(const Tensor& t) const {
  auto it = staging_out_.find(t.storage);
  if (it == staging_out_.end()) throw std::logic_error("read of a tensor that is not a graph output");
  std::vector<float> out(static_cast<size_t>(t.numel()));
  const uint8_t* src = it->second.slice().mapped + t.offset;
  if (t.dtype == DType::F32) {
    std::memcpy(out.data(), src, out.size() * 4);
  } else {
    const auto* h = reinterpret_cast<const uint16_t*>(src);
    for (size_t i = 0; i < out.size(); ++i) out[i] = numeric::half_to_float(h[i]);
  }
  return out;
}

std::vector<float> CompiledGraph::read(const std::string& name) const {
  for (const auto& [n, t] : graph_.outputs())
    if (n == name) return read(t);
  throw std::logic_error("no graph output named '" + name + "'");
}

}  // namespace longstream::graph
