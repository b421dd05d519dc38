// Shared declarations for every kernel: buffer references (tensors are addressed by
// 64-bit device addresses, so no binding range limits apply) and helpers.
#extension GL_EXT_buffer_reference : require
#extension GL_EXT_buffer_reference2 : require
#extension GL_EXT_shader_explicit_arithmetic_types_int64 : require
