#!/bin/sh
# The load-kind microbenchmarks of docs/performance.md ("Loads on llvmpipe, per CPU"):
# each shader has 1024 lanes sum 4096 words of their own rows (or, _uni, the same words),
# through one kind of load; loadbench prints the CPU cycles per 8-lane load instruction,
# with robustBufferAccess off and on. stlf reproduces, in plain C, the loop llvmpipe emits
# for one 8-lane buffer-address load. Not part of the build: needs glslangValidator, g++,
# gcc and a Vulkan loader with lavapipe.
#   benchmarks/load_kinds/run.sh [OUT_DIR]       (LP_NUM_THREADS=1: one core measured)
set -eu
src=$(cd "$(dirname "$0")" && pwd)
out=${1:-/tmp/longstream-load-kinds}
mkdir -p "$out"
cd "$out"
mk() {  # name, loop body
  { cat "$src/common.glsl"; printf 'void main() {\n  float s = 0.0; uint r = row();\n%s\n  finish(s);\n}\n' "$2"; } > "$1.comp"
  glslangValidator -V --target-env vulkan1.2 -o "$1.spv" "$1.comp" > /dev/null
}
mk bda32        '  for (uint i = 0; i < p.n; ++i) s += F32(p.data).v[r + i];'
mk bda32_uni    '  for (uint i = 0; i < p.n; ++i) s += F32(p.data).v[i];'
mk bda64        '  for (uint i = 0; i < p.n; i += 2) { uint64_t w = U64(p.data).v[(r + i) >> 1]; s += uintBitsToFloat(uint(w)) + uintBitsToFloat(uint(w >> 32)); }'
mk bda64_uni    '  for (uint i = 0; i < p.n; i += 2) { uint64_t w = U64(p.data).v[i >> 1]; s += uintBitsToFloat(uint(w)) + uintBitsToFloat(uint(w >> 32)); }'
mk bda128       '  for (uint i = 0; i < p.n; i += 4) { vec4 w = V4(p.data).v[(r + i) >> 2]; s += w.x + w.y + w.z + w.w; }'
mk ssbo32       '  for (uint i = 0; i < p.n; ++i) s += s32[r + i];'
mk ssbo32_uni   '  for (uint i = 0; i < p.n; ++i) s += s32[i];'
mk ssbo128      '  for (uint i = 0; i < p.n; i += 4) { vec4 w = s4[(r + i) >> 2]; s += w.x + w.y + w.z + w.w; }'
mk shared32     '  sh[gl_LocalInvocationID.x] = 1.0; barrier(); for (uint i = 0; i < p.n; ++i) s += sh[(gl_LocalInvocationID.x + i) & 4095];'
mk shared32_uni '  sh[gl_LocalInvocationID.x] = 1.0; barrier(); for (uint i = 0; i < p.n; ++i) s += sh[i & 4095];'
mk texel128     '  for (uint i = 0; i < p.n; i += 4) { vec4 w = texelFetch(tex, int((r + i) >> 2)); s += w.x + w.y + w.z + w.w; }'
mk texel128_uni '  for (uint i = 0; i < p.n; i += 4) { vec4 w = texelFetch(tex, int(i >> 2)); s += w.x + w.y + w.z + w.w; }'
mk image128     '  for (uint i = 0; i < p.n; i += 4) { vec4 w = imageLoad(img, int((r + i) >> 2)); s += w.x + w.y + w.z + w.w; }'
mk ubo128       '  for (uint i = 0; i < p.n; i += 4) { vec4 w = u[((r + i) >> 2) & 4095]; s += w.x + w.y + w.z + w.w; }'
mk ubo128_uni   '  for (uint i = 0; i < p.n; i += 4) { vec4 w = u[(i >> 2) & 4095]; s += w.x + w.y + w.z + w.w; }'
g++ -O2 -std=c++17 "$src/loadbench.cpp" -o loadbench -lvulkan
gcc -O2 -mavx2 "$src/stlf.c" -o stlf
all="bda32 bda32_uni bda64 bda64_uni bda128 ssbo32 ssbo32_uni ssbo128 shared32 shared32_uni texel128 texel128_uni image128 ubo128 ubo128_uni"
./stlf
LP_NUM_THREADS=1 ./loadbench 0 $all
LP_NUM_THREADS=1 ./loadbench 1 $all
