#pragma once
// Values produced by the safe unpickler. Nothing here is ever executed: classes the
// unpickler does not know stay as opaque `Object`s (class name, constructor arguments,
// state), and tensors are descriptions of a slice of a storage in the archive.
//
// All values of one pickle live in a PickleDocument's arena and refer to each other by
// raw pointer, so cyclic or deeply nested (hostile) pickles cannot leak or overflow the
// stack on destruction.
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "engine/weights/safetensors.hpp"

namespace longstream::convert {

// One `<root>/data/<key>` entry of the archive, as named by a persistent id.
struct StorageRef {
  std::string key;                      // entry name under data/
  std::string type_name;                // "torch.FloatStorage", ...
  std::optional<weights::DType> dtype;  // unset for storage types we cannot convert
  uint64_t numel = 0;                   // elements, as declared by the pickle
  std::string location;                 // "cpu", "cuda:0", ...
};

// torch._utils._rebuild_tensor_v2(storage, offset, size, stride, ...).
struct TensorRef {
  const StorageRef* storage = nullptr;
  uint64_t offset = 0;                  // in elements
  std::vector<int64_t> shape;
  std::vector<int64_t> strides;         // in elements
  bool requires_grad = false;
  uint64_t numel() const;
  bool is_contiguous() const;
};

struct PyValue {
  enum class Type { None, Bool, Int, BigInt, Float, String, Bytes, List, Tuple, Dict, Global, Object, Storage, Tensor };
  Type type = Type::None;
  bool boolean = false;
  int64_t integer = 0;
  double number = 0;
  std::string text;                     // String/Bytes payload, BigInt bytes, Global/Object "module.name"
  std::vector<PyValue*> items;          // List/Tuple items; Object constructor arguments
  std::vector<std::pair<PyValue*, PyValue*>> entries;  // Dict, in insertion order
  PyValue* state = nullptr;             // Object: BUILD state
  StorageRef* storage = nullptr;        // Storage
  TensorRef* tensor = nullptr;          // Tensor

  bool is(Type t) const { return type == t; }
  // Dict lookup by string key; nullptr when absent or not a dict.
  const PyValue* get(const std::string& key) const;
  // "dict", "tensor", "object argparse.Namespace", ...
  std::string describe() const;
};

class PickleDocument {
 public:
  PyValue* root = nullptr;

  PyValue* make(PyValue::Type type);
  StorageRef* make_storage();
  TensorRef* make_tensor();

 private:
  std::vector<std::unique_ptr<PyValue>> values_;
  std::vector<std::unique_ptr<StorageRef>> storages_;
  std::vector<std::unique_ptr<TensorRef>> tensors_;
};

}  // namespace longstream::convert
