#pragma once
// Tensors: up to 4 dims, contiguous, f32 or f16. A graph::Tensor is a value in a Graph:
// a storage id, a byte offset into it (so row slices are free views) and a shape.
#include <array>
#include <cstdint>
#include <initializer_list>
#include <string>

#include "graph/dtype.hpp"

namespace longstream::graph {

struct Shape {
  std::array<int64_t, 4> dims{1, 1, 1, 1};
  int rank = 0;
  Shape() = default;
  Shape(std::initializer_list<int64_t> d);
  int64_t operator[](int i) const { return dims[static_cast<size_t>(i)]; }
  int64_t& operator[](int i) { return dims[static_cast<size_t>(i)]; }
  int64_t numel() const;
  // Elements per index of the leading axis (product of the remaining dims).
  int64_t row_elements() const;
  int64_t last() const { return rank ? dims[static_cast<size_t>(rank - 1)] : 1; }
  bool operator==(const Shape& o) const;
  std::string str() const;
};

struct Tensor {
  static constexpr uint32_t kNone = UINT32_MAX;
  uint32_t storage = kNone;
  uint64_t offset = 0;  // bytes into the storage
  Shape shape;
  DType dtype = DType::F32;

  bool valid() const { return storage != kNone; }
  int64_t numel() const { return shape.numel(); }
  uint64_t bytes() const { return static_cast<uint64_t>(numel()) * element_size(dtype); }
  // Rows [begin, begin + count) of the leading axis, as a view.
  Tensor rows(int64_t begin, int64_t count) const;
  // Same memory, another shape with the same element count.
  Tensor reshape(Shape s) const;
};

}  // namespace longstream::graph
