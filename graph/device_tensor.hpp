#pragma once
// A tensor that lives outside any graph's planned memory: weights, KV caches, anything
// persistent. Graphs reference it with Graph::external().
#include <span>
#include <string>
#include <vector>

#include "graph/int8_matrix.hpp"
#include "graph/tensor.hpp"
#include "runtime/context.hpp"

namespace longstream::graph {

// The two kinds of I8 tensor: a weight matrix (its codes, then one f32 scale per row;
// graph/int8_matrix.hpp) or bare codes whose scales are a tensor of their own (the K/V rings,
// one scale per token and head).
enum class Int8Layout : uint8_t { RowScaledMatrix, Codes };

class DeviceTensor {
 public:
  DeviceTensor() = default;
  DeviceTensor(vk::Context& ctx, Shape shape, DType dtype, std::string name = "",
               Int8Layout int8 = Int8Layout::RowScaledMatrix);
  DeviceTensor(DeviceTensor&&) noexcept = default;
  DeviceTensor& operator=(DeviceTensor&&) noexcept = default;

  const Shape& shape() const { return shape_; }
  DType dtype() const { return dtype_; }
  const std::string& name() const { return name_; }
  int64_t numel() const { return shape_.numel(); }
  bool is_int8_matrix() const { return dtype_ == DType::I8 && int8_ == Int8Layout::RowScaledMatrix; }
  uint64_t bytes() const {
    return is_int8_matrix() ? int8_matrix_bytes(shape_) : static_cast<uint64_t>(numel()) * element_size(dtype_);
  }
  const vk::BufferSlice& slice() const { return allocation_.slice(); }
  bool valid() const { return static_cast<bool>(allocation_); }

  // Host float data, converted to the tensor's dtype (f16 rounds to nearest even; an int8
  // matrix quantises each row, numeric/int8_rows.hpp, and downloads as codes * scales; int8
  // codes are taken as they are, rounded and clamped to +-127).
  void upload(vk::Context& ctx, std::span<const float> values);
  // An int8 matrix's codes and row scales as they are (stored int8 weights).
  void upload_int8(vk::Context& ctx, std::span<const int8_t> codes, std::span<const float> scales);
  std::vector<float> download(vk::Context& ctx) const;
  void zero(vk::Context& ctx);

 private:
  vk::Allocation allocation_;
  Shape shape_;
  DType dtype_ = DType::F32;
  Int8Layout int8_ = Int8Layout::RowScaledMatrix;
  std::string name_;
};

}  // namespace longstream::graph
