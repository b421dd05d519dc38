#include "graph/graph.hpp"

#include <cstring>
#include <stdexcept>

#include "runtime/pipeline.hpp"
#include "runtime/vk_error.hpp"

namespace longstream::graph {

Tensor Graph::make(StorageKind kind, Shape shape, DType dtype, const std::string& name) {
  // Without f16 storage no kernel may touch an f16 tensor (its module would need
  // StorageBuffer16BitAccess); say so here rather than at pipeline creation.
  if (dtype == DType::F16 && !policy_.fp16)
    throw vk::DeviceUnsupported("f16 tensor" + (name.empty() ? std::string() : " '" + name + "'") + ": " +
                                (device_->fp16_unavailable().empty() ? std::string("f16 is off in this graph's kernel policy")
                                                                     : device_->fp16_unavailable()) +
                                "; use f32");
  Storage s;
  s.kind = kind;
  s.bytes = static_cast<uint64_t>(shape.numel()) * element_size(dtype);
  s.name = name;
  storages_.push_back(s);
  Tensor t;
  t.storage = static_cast<uint32_t>(storages_.size() - 1);
  t.shape = shape;
  t.dtype = dtype;
  return t;
}

Tensor Graph::input(const std::string& name, Shape shape, DType dtype) {
  Tensor t = make(StorageKind::Input, shape, dtype, name);
  inputs_.emplace_back(name, t);
  return t;
}

Tensor Graph::external(const DeviceTensor& tensor) {
  if (!tensor.valid()) throw std::invalid_argument("external tensor '" + tensor.name() + "' is not allocated");
  Tensor t = make(StorageKind::External, tensor.shape(), tensor.dtype(), tensor.name());
  storages_.back().external = &tensor;
  storages_.back().bytes = tensor.bytes();  // an int8 matrix's row scales follow its codes
  return t;
}

Tensor Graph::transient(Shape shape, DType dtype) { return make(StorageKind::Transient, shape, dtype, ""); }

Tensor Graph::params(const std::string& name, uint64_t bytes) {
  Tensor t = make(StorageKind::Params, Shape{static_cast<int64_t>((bytes + 3) / 4)}, DType::F32, name);
  return t;
}

Tensor Graph::constant_u32(const std::string& name, const std::vector<uint32_t>& values) {
  Tensor t = params(name, values.size() * 4);
  auto& init = storages_.back().initial;
  init.resize(values.size() * 4);
  std::memcpy(init.data(), values.data(), init.size());
  return t;
}

Tensor Graph::constant_f32(const std::string& name, const std::vector<float>& values, Shape shape) {
  Tensor t = params(name, values.size() * 4);
  auto& init = storages_.back().initial;
  init.resize(values.size() * 4);
  std::memcpy(init.data(), values.data(), init.size());
  if (shape.rank) {
    if (shape.numel() != static_cast<int64_t>(values.size())) throw std::invalid_argument("constant " + name + ": shape");
    t.shape = shape;
  }
  return t;
}

void Graph::output(const Tensor& t, const std::string& name) {
  storages_.at(t.storage).is_output = true;
  outputs_.emplace_back(name, t);
}

void Graph::add(Node node) {
  if (node.push.size() != vk::shader_push_bytes(node.pipeline.shader))
    throw std::logic_error("op " + node.label + ": push constants do not match " + vk::shader_name(node.pipeline.shader));
  for (uint32_t i = 0; i < node.address_slots; ++i) {
    shaders::Address slot;
    std::memcpy(&slot, node.push.data() + 8 * i, sizeof slot);
    if (slot.tensor >= node.addresses.size())
      throw std::logic_error("op " + node.label + ": push-constant address slot " + std::to_string(i) + " is not set");
  }
  for (const auto& t : node.addresses)
    if (!t.valid() || t.storage >= storages_.size()) throw std::logic_error("op " + node.label + " uses an invalid tensor");
  if (node.texels.size() > vk::kTexelBindings) throw std::logic_error("op " + node.label + ": too many texel views");
  for (const auto& v : node.texels)
    if (!v.tensor.valid() || v.tensor.storage >= storages_.size())
      throw std::logic_error("op " + node.label + " reads an invalid tensor through a texel view");
  nodes_.push_back(std::move(node));
}

}  // namespace longstream::graph
