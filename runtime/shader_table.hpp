#pragma once
// The SPIR-V modules compiled from shaders/ at build time (cmake/EmbedShaders.cmake),
// indexed by the generated shaders::ShaderId (shaders/shader_interface.hpp).
#include <cstddef>
#include <cstdint>

namespace longstream::shaders {

// Every pipeline's push-constant block; the Vulkan minimum for maxPushConstantsSize.
inline constexpr uint32_t kPushConstantBytes = 128;

// A device-address slot of a generated Push struct: the index of a tensor in the
// dispatch's address list, replaced by the tensor's 64-bit device address when the
// dispatch is recorded. A slot left unset is an error at recording time. In the shader
// the slot is a uvec2 (low word first, so the little-endian uint64_t written here), which
// needs no shaderInt64.
struct Address {
  uint32_t tensor = ~0u;
  uint32_t reserved = 0;
};
static_assert(sizeof(Address) == 8, "an address slot is a 64-bit device address");

struct ShaderBlob {
  const char* name;
  const uint32_t* words;
  size_t word_count;
  const uint32_t* constant_ids;  // specialization constant ids, in Constants field order
  uint32_t constant_count;
  uint32_t push_bytes;           // size of the shader's push-constant block
};

extern const ShaderBlob kShaderTable[];
extern const size_t kShaderTableSize;

}  // namespace longstream::shaders
