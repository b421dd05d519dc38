// Fuzzes the safetensors header validation: any input must either be rejected with a
// SafetensorsError or yield tensors whose every byte lies inside the input.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "engine/weights/safetensors.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace longstream::weights;
  try {
    SafetensorsFile f = SafetensorsFile::from_memory(data, size, "fuzz");
    for (const TensorView& t : f.tensors()) {
      if (t.data < data || t.data + t.nbytes > data + size) __builtin_trap();
      if (t.numel() <= 4096) (void)f.to_f64(t.name);  // touches every byte of the range
    }
    for (const auto& [k, v] : f.metadata()) (void)(k.size() + v.size());
  } catch (const SafetensorsError&) {
  }
  return 0;
}
