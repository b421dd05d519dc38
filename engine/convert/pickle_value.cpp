#include "engine/convert/pickle_value.hpp"

namespace longstream::convert {

uint64_t TensorRef::numel() const {
  uint64_t n = 1;
  for (int64_t d : shape) n *= static_cast<uint64_t>(d);
  return n;
}

bool TensorRef::is_contiguous() const {
  int64_t expected = 1;
  for (size_t i = shape.size(); i-- > 0;) {
    if (shape[i] != 1 && strides[i] != expected) return false;
    expected *= shape[i];
  }
  return true;
}

const PyValue* PyValue::get(const std::string& key) const {
  if (type != Type::Dict) return nullptr;
  for (const auto& [k, v] : entries)
    if (k->type == Type::String && k->text == key) return v;
  return nullptr;
}

std::string PyValue::describe() const {
  switch (type) {
    case Type::None: return "None";
    case Type::Bool: return "bool";
    case Type::Int: return "int";
    case Type::BigInt: return "int";
    case Type::Float: return "float";
    case Type::String: return "str";
    case Type::Bytes: return "bytes";
    case Type::List: return "list";
    case Type::Tuple: return "tuple";
    case Type::Dict: return "dict";
    case Type::Global: return "global " + text;
    case Type::Object: return "object " + text;
    case Type::Storage: return "storage";
    case Type::Tensor: return "tensor";
  }
  return "?";
}

PyValue* PickleDocument::make(PyValue::Type type) {
  values_.push_back(std::make_unique<PyValue>());
  values_.back()->type = type;
  return values_.back().get();
}

StorageRef* PickleDocument::make_storage() {
  storages_.push_back(std::make_unique<StorageRef>());
  return storages_.back().get();
}

TensorRef* PickleDocument::make_tensor() {
  tensors_.push_back(std::make_unique<TensorRef>());
  return tensors_.back().get();
}

}  // namespace longstream::convert
