// Fuzzes the whole checkpoint reader (ZIP directory, pickle, storage lookup, tensor
// copy): inputs are rejected with a CheckpointError or read strictly within bounds.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "engine/convert/torch_checkpoint.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace longstream::convert;
  try {
    TorchCheckpoint ckpt = TorchCheckpoint::from_memory(data, size, "fuzz");
    StateDict sd = select_state_dict(ckpt);
    for (const auto& [name, t] : sd.tensors) {
      if (t->numel() > (1u << 16)) continue;
      std::vector<float> out(t->numel());
      ckpt.copy_tensor(*t, longstream::weights::DType::F32, reinterpret_cast<uint8_t*>(out.data()));
    }
  } catch (const CheckpointError&) {
  }
  return 0;
}
