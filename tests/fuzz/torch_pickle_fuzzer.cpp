// Fuzzes the safe unpickler on raw data.pkl bytes: every input must be decoded or
// rejected with a CheckpointError, without crashing, leaking or executing anything.
#include <cstddef>
#include <cstdint>

#include "engine/convert/unpickler.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace longstream::convert;
  try {
    PickleDocument doc = unpickle({data, size}, "fuzz", [](const StorageRef&) {});
    (void)doc.root->describe();
  } catch (const CheckpointError&) {
  }
  return 0;
}
