// Fuzzes the whole checkpoint reader (ZIP directory, pickle, storage lookup, state-dict
// selection, tensor copy to every output dtype): inputs are rejected with a
// CheckpointError or read strictly within bounds. The fuzz build skips the ZIP CRC-32
// (FUZZING_BUILD_MODE_UNSAFE_FOR_PRODUCTION) so that mutated members get past it.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "engine/convert/torch_checkpoint.hpp"
#include "tests/fuzz/fuzz_targets.hpp"

namespace longstream::fuzz {

bool torch_checkpoint(const uint8_t* data, size_t size) {
  using namespace longstream::convert;
  using longstream::weights::DType;
  try {
    TorchCheckpoint ckpt = TorchCheckpoint::from_memory(data, size, "fuzz");
    StateDict sd = select_state_dict(ckpt);
    for (const auto& [name, t] : sd.tensors) {
      if (t->numel() > (1u << 16)) continue;
      // Exactly numel elements: AddressSanitizer reports any write past the end.
      std::vector<float> f32(t->numel());
      ckpt.copy_tensor(*t, DType::F32, reinterpret_cast<uint8_t*>(f32.data()));
      if (t->numel() > 4096) continue;
      std::vector<uint16_t> half(t->numel());
      ckpt.copy_tensor(*t, DType::F16, reinterpret_cast<uint8_t*>(half.data()));
      ckpt.copy_tensor(*t, DType::BF16, reinterpret_cast<uint8_t*>(half.data()));
    }
    return true;
  } catch (const CheckpointError&) {
    return false;
  }
}

}  // namespace longstream::fuzz
