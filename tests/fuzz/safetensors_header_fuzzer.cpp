// Fuzzes the safetensors header validation: any input must either be rejected with a
// SafetensorsError or yield tensors whose every byte lies inside the input.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "engine/weights/safetensors.hpp"
#include "tests/fuzz/fuzz_targets.hpp"

namespace longstream::fuzz {

bool safetensors_header(const uint8_t* data, size_t size) {
  using namespace longstream::weights;
  try {
    SafetensorsFile f = SafetensorsFile::from_memory(data, size, "fuzz");
    for (const TensorView& t : f.tensors()) {
      if (t.data < data || t.nbytes > size || t.data + t.nbytes > data + size)
        throw InvariantError("tensor '" + t.name + "' lies outside the input");
      if (t.numel() <= 4096) {
        (void)f.to_f64(t.name);  // touches every byte of the range
        std::vector<float> f32(t.numel());
        std::vector<uint16_t> f16(t.numel());
        copy_as_f32(t, f32);
        copy_as_f16(t, f16);
      }
    }
    for (const auto& [k, v] : f.metadata()) (void)(k.size() + v.size());
    return true;
  } catch (const SafetensorsError&) {
    return false;
  }
}

}  // namespace longstream::fuzz
