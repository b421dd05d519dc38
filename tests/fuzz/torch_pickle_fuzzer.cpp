// Fuzzes the safe unpickler on raw data.pkl bytes: every input must be decoded or
// rejected with a CheckpointError, without crashing, leaking or executing anything.
#include <cstddef>
#include <cstdint>

#include "engine/convert/unpickler.hpp"
#include "tests/fuzz/fuzz_targets.hpp"

namespace longstream::fuzz {

bool torch_pickle(const uint8_t* data, size_t size) {
  using namespace longstream::convert;
  try {
    PickleDocument doc = unpickle({data, size}, "fuzz", [](const StorageRef&) {});
    if (!doc.root) throw InvariantError("unpickle returned a document without a root");
    (void)doc.root->describe();
    return true;
  } catch (const CheckpointError&) {
    return false;
  }
}

}  // namespace longstream::fuzz
