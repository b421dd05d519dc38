#pragma once
// A minimal, safe unpickler for the data.pkl that torch.save writes (pickle protocol 2,
// plus the plain-data opcodes of protocols 3-4). It builds PyValues and never executes
// anything:
//   * collections.OrderedDict           -> Dict
//   * torch._utils._rebuild_tensor_v2    -> Tensor (also _rebuild_tensor, _rebuild_parameter)
//   * persistent ids ('storage', torch.<T>Storage, key, location, numel) -> Storage
//   * NEWOBJ of any class (argparse.Namespace, ...) and a short list of plain-data
//     constructors (numpy scalars/arrays, _codecs.encode, set, ...) -> opaque Object
// Calling any other global (REDUCE), and any opcode outside the supported set, is an
// error: a legitimate checkpoint never needs it, a malicious one would.
#include <cstdint>
#include <functional>
#include <span>
#include <string>

#include "engine/convert/checkpoint_error.hpp"
#include "engine/convert/pickle_value.hpp"

namespace longstream::convert {

// Called once per distinct storage key, before any tensor uses it; throws to reject
// (e.g. when the archive has no such entry).
using StorageCheck = std::function<void(const StorageRef&)>;

// Throws CheckpointError ("<label>: pickle: <problem> at byte N").
PickleDocument unpickle(std::span<const uint8_t> bytes, const std::string& label, const StorageCheck& check_storage);

}  // namespace longstream::convert
