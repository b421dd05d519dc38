#pragma once
#include <cstddef>
#include <cstdint>

namespace longstream::graph {

// Element type of a device tensor. I8: symmetric int8 codes (issue 31: int8 weights and
// K/V caches); their scales live in a tensor of their own.
enum class DType : uint8_t { F32, F16, I8 };

inline size_t element_size(DType t) { return t == DType::F32 ? 4 : t == DType::F16 ? 2 : 1; }
inline const char* dtype_name(DType t) { return t == DType::F32 ? "f32" : t == DType::F16 ? "f16" : "int8"; }

}  // namespace longstream::graph
