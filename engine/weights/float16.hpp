#pragma once
// IEEE half and bfloat16 <-> float conversions (round to nearest even), used when
// weights are converted between the stored dtype and the dtype the engine wants.
#include <cstdint>

#include "graph/float16.hpp"

namespace longstream::weights {

inline float f16_to_f32(uint16_t h) { return graph::half_to_float(h); }
inline uint16_t f32_to_f16(float f) { return graph::float_to_half(f); }
float bf16_to_f32(uint16_t b);
uint16_t f32_to_bf16(float f);

}  // namespace longstream::weights
