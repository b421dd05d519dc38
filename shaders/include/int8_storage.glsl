// Int8 tensors (graph::DType::I8: symmetric codes in [-127, 127]; their f32 scales live in
// a tensor of their own). Codes are converted to and from 32-bit types at each load and
// store, so a module needs only StorageBuffer8BitAccess, never the Int8 arithmetic
// capability. Include after common.glsl.
#extension GL_EXT_shader_8bit_storage : require

layout(buffer_reference, std430, buffer_reference_align = 1) buffer Bytes { int8_t v[]; };
layout(buffer_reference, std430, buffer_reference_align = 4) buffer Bytes4 { i8vec4 v[]; };

// The scale of a run of values whose largest magnitude is `amax` (0 for an all-zero run).
float int8_scale(float amax) { return amax / 127.0; }

// The code of x at 1/scale (0 for a zero scale): nearest, ties to even, within +-127. An
// int, converted to int8_t only in the store (an int8_t value outside storage needs Int8).
int int8_code(float x, float inv_scale) { return int(clamp(roundEven(x * inv_scale), -127.0, 127.0)); }
float int8_inverse(float scale) { return scale > 0.0 ? 1.0 / scale : 0.0; }
