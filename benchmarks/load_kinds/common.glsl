// Shared head of the load-kind shaders (benchmarks/load_kinds/run.sh appends each main()).
#version 460
#extension GL_EXT_buffer_reference : require
#extension GL_EXT_shader_explicit_arithmetic_types_int64 : require
layout(local_size_x = 64) in;
layout(buffer_reference, std430, buffer_reference_align = 4) buffer F32 { float v[]; };
layout(buffer_reference, std430, buffer_reference_align = 8) buffer U64 { uint64_t v[]; };
layout(buffer_reference, std430, buffer_reference_align = 16) buffer V4 { vec4 v[]; };
layout(push_constant) uniform P { uint64_t data; uint64_t out_addr; uint n; uint stride; } p;
layout(set = 0, binding = 0, std430) readonly buffer S32 { float s32[]; };
layout(set = 0, binding = 1, std430) readonly buffer S4 { vec4 s4[]; };
layout(set = 0, binding = 2) uniform samplerBuffer tex;
layout(set = 0, binding = 3, rgba32f) uniform readonly imageBuffer img;
layout(set = 0, binding = 4, std140) uniform U { vec4 u[4096]; };
shared float sh[4096];
// Each lane sums p.n values (words) of its own row (row = invocation, rows p.stride words apart).
uint row() { return gl_GlobalInvocationID.x * p.stride; }
void finish(float s) { F32(p.out_addr).v[gl_GlobalInvocationID.x] = s; }
