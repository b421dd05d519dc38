#pragma once
// The SPIR-V modules compiled from shaders/ at build time (see cmake/EmbedShaders.cmake).
#include <cstddef>
#include <cstdint>

namespace longstream::shaders {

struct ShaderBlob {
  const char* name;
  const uint32_t* words;
  size_t word_count;
};

extern const ShaderBlob kShaderTable[];
extern const size_t kShaderTableSize;

}  // namespace longstream::shaders
