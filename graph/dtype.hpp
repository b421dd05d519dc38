#pragma once
#include <cstddef>
#include <cstdint>

namespace longstream::graph {

// Element type of a device tensor.
enum class DType : uint8_t { F32, F16 };

inline size_t element_size(DType t) { return t == DType::F32 ? 4 : 2; }
inline const char* dtype_name(DType t) { return t == DType::F32 ? "f32" : "f16"; }

}  // namespace longstream::graph
