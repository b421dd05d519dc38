#pragma once
// Strict binding of a weight file to the network: every tensor the manifest says the
// network reads must be present (official `longstream.` name, or the same name with
// a `sampler.` prefix), with the manifest's shape and a float dtype (F32/F16/BF16), or
// as int8 codes with their scales (engine/weights/int8_weights.hpp).
//
//   auto file = SafetensorsFile::open(path);
//   WeightSet weights = WeightSet::bind(file);          // throws WeightError
//   if (!weights.warning().empty()) std::cerr << weights.warning() << "\n";
//   std::cout << weights.summary().line() << "\n";
//   const TensorView& w = weights.get("longstream.aggregator.frame_blocks.0.attn.qkv.weight");
#include <cstdint>
#include <map>
#include <stdexcept>
#include <string>
#include <unordered_map>
#include <vector>

#include "engine/weights/model_config.hpp"
#include "engine/weights/safetensors.hpp"
#include "engine/weights/weight_manifest.hpp"

namespace longstream::weights {

class WeightError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct WeightSummary {
  size_t tensors = 0;                       // manifest tensors found in the file
  int64_t parameters = 0;
  uint64_t bytes = 0;                       // as stored in the file
  std::map<DType, size_t> tensors_by_dtype;
  // "1,191,159,833 parameters in 1412 tensors, F32, 4.44 GiB"
  std::string line() const;
};

class WeightSet {
 public:
  // `file` must outlive the WeightSet. Throws WeightError with one message listing
  // every missing, mis-shaped or wrongly typed tensor.
  static WeightSet bind(const SafetensorsFile& file, const ModelConfig& config);
  // Same, with the config read from the file's `config` metadata (ConfigError if bad).
  static WeightSet bind(const SafetensorsFile& file);

  const ModelConfig& config() const { return config_; }
  const std::vector<WeightSpec>& manifest() const { return manifest_; }
  bool has(const std::string& name) const { return bound_.count(name) != 0; }
  // `name` is the official key ("longstream. ..."). Throws WeightError when absent.
  const TensorView& get(const std::string& name) const;
  // f32 values (codes * scales for an int8 weight).
  std::vector<float> to_f32(const std::string& name) const;
  // The scales of a weight stored as int8 codes, else nullptr.
  const TensorView* int8_scales(const std::string& name) const;
  // One line naming the tensors the network never reads and the unknown tensors,
  // prefixed by the file name; empty when there are none. The caller prints it.
  const std::string& warning() const { return warning_; }
  const WeightSummary& summary() const { return summary_; }

 private:
  ModelConfig config_;
  std::vector<WeightSpec> manifest_;
  std::unordered_map<std::string, const TensorView*> bound_;
  std::unordered_map<std::string, const TensorView*> int8_scales_;
  std::string warning_;
  WeightSummary summary_;
  std::string path_;
};

// The official key for a stored name: `sampler.longstream.X` -> `longstream.X`.
std::string canonical_weight_name(const std::string& stored_name);

}  // namespace longstream::weights
