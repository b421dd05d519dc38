// 64-bit loads for the CPU kernels (linear_regblock, attention_lanes): load64(address, i)
// is the i-th 8-byte word at a tensor address as a uvec2 (low word, high word). On
// llvmpipe a uint64_t load is one load per lane, the fastest way to read two floats or
// four halves there (docs/performance.md). A module that declares a 64-bit integer needs
// the Int64 capability, which a device without shaderInt64 (SwiftShader) must not be
// given, so the family's `noint64` variant (NO_INT64, chosen by the kernel policy's
// int64 key) reads the same words as uvec2 instead. Include after common.glsl.
#ifdef NO_INT64
layout(buffer_reference, std430, buffer_reference_align = 8) buffer Words64 { uvec2 v[]; };
#define load64(address, i) (Words64(address).v[i])
#else
#extension GL_EXT_shader_explicit_arithmetic_types_int64 : require
layout(buffer_reference, std430, buffer_reference_align = 8) buffer Words64 { uint64_t v[]; };
#define load64(address, i) unpack32(Words64(address).v[i])
#endif
