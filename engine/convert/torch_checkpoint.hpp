#pragma once
// A PyTorch zip checkpoint (torch.save, `_use_new_zipfile_serialization`, the default
// since 1.6): `<root>/data.pkl` (any root folder name) plus one stored entry
// `<root>/data/<key>` per storage. Nothing is executed while reading it (see
// unpickler.hpp); every storage the pickle names must exist and be large enough.
//
//   TorchCheckpoint ckpt = TorchCheckpoint::open("50_longstream.pt");
//   StateDict sd = select_state_dict(ckpt);            // "model" / "state_dict" / top level
//   for (auto& [name, tensor] : sd.tensors) ckpt.copy_tensor(*tensor, DType::F32, dst);
#include <memory>
#include <string>
#include <unordered_set>
#include <utility>
#include <vector>

#include "engine/convert/pickle_value.hpp"
#include "engine/convert/zip_archive.hpp"

namespace longstream::convert {

class TorchCheckpoint {
 public:
  // Throws CheckpointError ("<path>: ...").
  static TorchCheckpoint open(const std::string& path);
  static TorchCheckpoint from_memory(const uint8_t* bytes, size_t size, std::string label);

  const std::string& path() const { return zip_.label(); }
  const std::string& root_folder() const { return root_; }
  const PyValue& root() const { return *doc_->root; }

  // Writes the tensor's elements in row-major order, converted to `out` (F32, F16 or
  // BF16), at `dst` (numel x element size bytes). Same-dtype copies are bit exact.
  // Verifies the storage's CRC-32 the first time it is read.
  void copy_tensor(const TensorRef& tensor, weights::DType out, uint8_t* dst) const;

 private:
  TorchCheckpoint() = default;
  void load();
  std::span<const uint8_t> storage_bytes(const StorageRef& storage) const;

  ZipArchive zip_;
  std::string root_;
  std::unique_ptr<PickleDocument> doc_;
  std::shared_ptr<std::unordered_set<std::string>> verified_ = std::make_shared<std::unordered_set<std::string>>();
};

struct StateDict {
  std::string source;                                          // "model", "state_dict" or "top level"
  bool stripped_sampler_prefix = false;
  std::vector<std::pair<std::string, const TensorRef*>> tensors;  // in checkpoint order
  std::vector<std::string> non_tensor_keys;                    // entries that are not tensors
};

// Picks the state dict like the official loader: ckpt["model"] if it is a dict, else
// ckpt["state_dict"] if it is a dict, else the checkpoint itself; if the first key
// starts with "sampler.longstream.", the first "sampler." of every key is removed.
StateDict select_state_dict(const TorchCheckpoint& checkpoint);

}  // namespace longstream::convert
