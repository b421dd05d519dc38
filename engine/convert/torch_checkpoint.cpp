#include "engine/convert/torch_checkpoint.hpp"

#include <cstring>

#include "engine/convert/unpickler.hpp"
#include "numeric/float16.hpp"

namespace longstream::convert {

namespace {

using weights::DType;

template <typename T>
T load(const uint8_t* p) {
  T v;
  std::memcpy(&v, p, sizeof(T));
  return v;
}

float read_as_f32(const uint8_t* p, DType in) {
  switch (in) {
    case DType::F32: return load<float>(p);
    case DType::F16: return numeric::half_to_float(load<uint16_t>(p));
    case DType::BF16: return numeric::bfloat16_to_float(load<uint16_t>(p));
    case DType::F64: return static_cast<float>(load<double>(p));
    case DType::I64: return static_cast<float>(load<int64_t>(p));
    case DType::I32: return static_cast<float>(load<int32_t>(p));
    case DType::I16: return load<int16_t>(p);
    case DType::I8: return load<int8_t>(p);
    case DType::U8: return *p;
    case DType::BOOL: return *p ? 1.0f : 0.0f;
  }
  return 0;
}

void write_from_f32(float v, DType out, uint8_t* dst) {
  if (out == DType::F32) {
    std::memcpy(dst, &v, 4);
  } else {
    uint16_t h = out == DType::F16 ? numeric::float_to_half(v) : numeric::float_to_bfloat16(v);
    std::memcpy(dst, &h, 2);
  }
}

// `count` elements, `stride` elements apart, from src to consecutive dst.
void copy_run(const uint8_t* src, uint64_t stride, uint64_t count, DType in, DType out, uint8_t* dst) {
  const size_t in_size = weights::dtype_size(in), out_size = weights::dtype_size(out);
  if (in == out && stride == 1) {
    std::memcpy(dst, src, count * in_size);
    return;
  }
  for (uint64_t i = 0; i < count; ++i) {
    const uint8_t* s = src + i * stride * in_size;
    if (in == out) std::memcpy(dst + i * out_size, s, in_size);
    else write_from_f32(read_as_f32(s, in), out, dst + i * out_size);
  }
}

}  // namespace

TorchCheckpoint TorchCheckpoint::open(const std::string& path) {
  TorchCheckpoint ckpt;
  ckpt.zip_ = ZipArchive::open(path);
  ckpt.load();
  return ckpt;
}

TorchCheckpoint TorchCheckpoint::from_memory(const uint8_t* bytes, size_t size, std::string label) {
  TorchCheckpoint ckpt;
  ckpt.zip_ = ZipArchive::from_memory(bytes, size, std::move(label));
  ckpt.load();
  return ckpt;
}

void TorchCheckpoint::load() {
  const std::string& label = zip_.label();
  const ZipEntry* pickle = nullptr;
  for (const ZipEntry& e : zip_.entries()) {
    const auto slash = e.name.find('/');
    if (slash == std::string::npos || e.name.compare(slash, std::string::npos, "/data.pkl") != 0) continue;
    if (pickle) throw CheckpointError(label + ": more than one <root>/data.pkl in the archive");
    pickle = &e;
    root_ = e.name.substr(0, slash);
  }
  if (!pickle) throw CheckpointError(label + ": no <root>/data.pkl entry: not a PyTorch zip checkpoint");
  zip_.verify_crc(*pickle);
  if (const ZipEntry* order = zip_.find(root_ + "/byteorder")) {
    auto bytes = zip_.data(*order);
    std::string text(bytes.begin(), bytes.end());
    if (text != "little") throw CheckpointError(label + ": byte order '" + text + "' is not supported (only little)");
  }

  auto check_storage = [this, &label](const StorageRef& s) {
    const ZipEntry* e = zip_.find(root_ + "/data/" + s.key);
    if (!e)
      throw CheckpointError(label + ": storage '" + s.key + "' named by the pickle has no entry '" + root_ +
                            "/data/" + s.key + "' in the archive");
    if (s.dtype && e->size / weights::dtype_size(*s.dtype) < s.numel)
      throw CheckpointError(label + ": storage entry '" + e->name + "' has " + std::to_string(e->size) +
                            " bytes, too few for " + std::to_string(s.numel) + " elements of " +
                            weights::dtype_name(*s.dtype));
  };
  doc_ = std::make_unique<PickleDocument>(unpickle(zip_.data(*pickle), label, check_storage));
}

std::span<const uint8_t> TorchCheckpoint::storage_bytes(const StorageRef& storage) const {
  const ZipEntry* e = zip_.find(root_ + "/data/" + storage.key);
  if (!e) throw CheckpointError(path() + ": storage '" + storage.key + "' has no entry in the archive");
  if (verified_->insert(storage.key).second) zip_.verify_crc(*e);
  return zip_.data(*e);
}

void TorchCheckpoint::copy_tensor(const TensorRef& t, DType out, uint8_t* dst) const {
  if (out != DType::F32 && out != DType::F16 && out != DType::BF16)
    throw CheckpointError(path() + ": can only convert tensors to F32, F16 or BF16");
  if (!t.storage->dtype)
    throw CheckpointError(path() + ": storage '" + t.storage->key + "' has type " + t.storage->type_name +
                          ", which cannot be converted");
  const DType in = *t.storage->dtype;
  const size_t in_size = weights::dtype_size(in), out_size = weights::dtype_size(out);
  const uint8_t* base = storage_bytes(*t.storage).data();
  const uint64_t numel = t.numel();
  if (numel == 0) return;
  if (t.is_contiguous()) {
    copy_run(base + t.offset * in_size, 1, numel, in, out, dst);
    return;
  }
  // Odometer over all but the last dimension; the last is one strided run. The view
  // was bounds-checked against the storage when the pickle was read.
  const size_t rank = t.shape.size();
  const uint64_t inner = static_cast<uint64_t>(t.shape[rank - 1]);
  const uint64_t inner_stride = static_cast<uint64_t>(t.strides[rank - 1]);
  std::vector<int64_t> index(rank, 0);
  for (uint64_t done = 0; done < numel; done += inner) {
    uint64_t offset = t.offset;
    for (size_t d = 0; d + 1 < rank; ++d) offset += static_cast<uint64_t>(index[d]) * static_cast<uint64_t>(t.strides[d]);
    copy_run(base + offset * in_size, inner_stride, inner, in, out, dst + done * out_size);
    for (size_t d = rank - 1; d-- > 0;) {
      if (++index[d] < t.shape[d]) break;
      index[d] = 0;
    }
  }
}

StateDict select_state_dict(const TorchCheckpoint& checkpoint) {
  const PyValue& root = checkpoint.root();
  if (!root.is(PyValue::Type::Dict))
    throw CheckpointError(checkpoint.path() + ": the top level of the checkpoint is " + root.describe() + ", not a dict");
  StateDict sd;
  const PyValue* dict = &root;
  sd.source = "top level";
  if (const PyValue* m = root.get("model"); m && m->is(PyValue::Type::Dict)) {
    dict = m;
    sd.source = "model";
  } else if (const PyValue* s = root.get("state_dict"); s && s->is(PyValue::Type::Dict)) {
    dict = s;
    sd.source = "state_dict";
  }
  static const std::string sampler = "sampler.", sampler_model = "sampler.longstream.";
  for (const auto& [key, value] : dict->entries) {
    if (!key->is(PyValue::Type::String))
      throw CheckpointError(checkpoint.path() + ": state dict (" + sd.source + ") has a key of type " + key->describe());
    if (sd.tensors.empty() && sd.non_tensor_keys.empty()) sd.stripped_sampler_prefix = key->text.rfind(sampler_model, 0) == 0;
    std::string name = key->text;
    if (sd.stripped_sampler_prefix)
      if (auto pos = name.find(sampler); pos != std::string::npos) name.erase(pos, sampler.size());
    if (value->is(PyValue::Type::Tensor)) sd.tensors.emplace_back(std::move(name), value->tensor);
    else sd.non_tensor_keys.push_back(std::move(name));
  }
  return sd;
}

}  // namespace longstream::convert
