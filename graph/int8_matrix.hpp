#pragma once
// An int8 weight matrix on the device (DType::I8, numeric/int8_rows.hpp): the row-major
// codes of its [rows, ...] shape, then, at the next 16-byte boundary, one f32 scale per
// row (the leading axis: a GEMM's output channel). One allocation, so a weight stays one
// tensor for the ops that take it; the GEMM finds the scales with int8_row_scales.
#include <cstdint>

#include "graph/tensor.hpp"

namespace longstream::graph {

inline uint64_t int8_scales_offset(int64_t numel) { return (static_cast<uint64_t>(numel) + 15) / 16 * 16; }
inline uint64_t int8_matrix_bytes(const Shape& shape) {
  return int8_scales_offset(shape.numel()) + static_cast<uint64_t>(shape[0]) * sizeof(float);
}

// The row scales of a whole int8 matrix tensor, as an f32 [rows] view of its storage.
inline Tensor int8_row_scales(const Tensor& codes) {
  Tensor s = codes;
  s.offset = codes.offset + int8_scales_offset(codes.numel());
  s.shape = Shape{codes.shape[0]};
  s.dtype = DType::F32;
  return s;
}

}  // namespace longstream::graph
