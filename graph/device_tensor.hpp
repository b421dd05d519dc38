#pragma once
// A tensor that lives outside any graph's planned memory: weights, KV caches, anything
// persistent. Graphs reference it with Graph::external().
#include <span>
#include <string>
#include <vector>

#include "graph/tensor.hpp"
#include "runtime/context.hpp"

namespace longstream::graph {

class DeviceTensor {
 public:
  DeviceTensor() = default;
  DeviceTensor(vk::Context& ctx, Shape shape, DType dtype, std::string name = "");
  DeviceTensor(DeviceTensor&&) noexcept = default;
  DeviceTensor& operator=(DeviceTensor&&) noexcept = default;

  const Shape& shape() const { return shape_; }
  DType dtype() const { return dtype_; }
  const std::string& name() const { return name_; }
  int64_t numel() const { return shape_.numel(); }
  uint64_t bytes() const { return static_cast<uint64_t>(numel()) * element_size(dtype_); }
  const vk::BufferSlice& slice() const { return allocation_.slice(); }
  bool valid() const { return static_cast<bool>(allocation_); }

  // Host float data, converted to the tensor's dtype (f16 rounds to nearest even; int8
  // takes the codes, rounded and clamped to +-127; their scales are another tensor).
  void upload(vk::Context& ctx, std::span<const float> values);
  std::vector<float> download(vk::Context& ctx) const;
  void zero(vk::Context& ctx);

 private:
  vk::Allocation allocation_;
  Shape shape_;
  DType dtype_ = DType::F32;
  std::string name_;
};

}  // namespace longstream::graph
