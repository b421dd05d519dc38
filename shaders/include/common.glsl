// Shared declarations for every kernel. Tensors are addressed by 64-bit buffer device
// addresses passed in push constants, so no descriptor binding range limit applies
// (tensors larger than maxStorageBufferRange work unchanged). An address is a uvec2
// (low word, high word: GL_EXT_buffer_reference_uvec2), never a uint64_t, so no module
// needs the Int64 capability just to take its tensors: devices without shaderInt64
// (SwiftShader) run every kernel. Only the int64 variants of linear_regblock and
// attention_lanes declare 64-bit integers (their 64-bit loads; `noint64` replaces them).
#extension GL_EXT_buffer_reference : require
#extension GL_EXT_buffer_reference2 : require
#extension GL_EXT_buffer_reference_uvec2 : require
#extension GL_EXT_shader_explicit_arithmetic_types_float16 : require
#extension GL_EXT_shader_16bit_storage : require

layout(buffer_reference, std430, buffer_reference_align = 4) buffer Floats { float v[]; };
layout(buffer_reference, std430, buffer_reference_align = 16) buffer Floats4 { vec4 v[]; };
layout(buffer_reference, std430, buffer_reference_align = 2) buffer Halfs { float16_t v[]; };
layout(buffer_reference, std430, buffer_reference_align = 8) buffer Halfs4 { f16vec4 v[]; };
layout(buffer_reference, std430, buffer_reference_align = 4) buffer Uints { uint v[]; };
layout(buffer_reference, std430, buffer_reference_align = 4) buffer Ints { int v[]; };

// Linear invocation index over a 2D dispatch (x up to 65535 groups, then y). Macros, not
// functions: gl_WorkGroupSize must be read after the shader's local_size declaration,
// or glslang folds it to its default of 1.
#define flat_workgroup() (gl_WorkGroupID.y * gl_NumWorkGroups.x + gl_WorkGroupID.x)
#define flat_invocation() (flat_workgroup() * gl_WorkGroupSize.x + gl_LocalInvocationID.x)
