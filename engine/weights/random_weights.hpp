#pragma once
// Deterministic random weights for a ModelConfig, for --random-weights benchmarks and
// tests that need a full-size model without the checkpoint. Values follow the scales of
// ../shared/golden/README.md section 3 (Linear N(0, 1/fan_in), LayerNorm 1 + N(0, 0.1^2),
// LayerScale U(0.2, 0.5), tokens N(0, 0.5^2), ...), so activations stay in a realistic
// range. Each tensor is generated on its own from (seed, name): the full 4.4 GB model
// never has to be held in memory, and the values do not depend on the order of calls
// or on the number of threads.
//
//   RandomWeights random(cfg);
//   for (const WeightSpec& w : random.manifest()) {
//     std::vector<float> values(w.numel());
//     random.fill(w, values);
//     upload(w.name, values);
//   }
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "engine/weights/model_config.hpp"
#include "engine/weights/safetensors.hpp"
#include "engine/weights/weight_manifest.hpp"

namespace longstream::weights {

class RandomWeights {
 public:
  static constexpr uint64_t kDefaultSeed = 20240611;
  explicit RandomWeights(const ModelConfig& config, uint64_t seed = kDefaultSeed);

  const std::vector<WeightSpec>& manifest() const { return manifest_; }
  const WeightSpec& spec(const std::string& name) const;  // throws std::out_of_range
  // out.size() must equal spec.numel(); throws std::invalid_argument otherwise.
  void fill(const WeightSpec& spec, std::span<float> out) const;
  std::vector<float> generate(const std::string& name) const;

 private:
  std::vector<WeightSpec> manifest_;
  uint64_t seed_;
};

struct RandomWeightsFile {
  size_t tensors = 0;
  int64_t parameters = 0;
  uint64_t bytes = 0;  // data block
};

// Writes the random weights of `config` and `seed` as a weight file: every tensor of the
// manifest (read by inference or not, as the official state dict has them) under its
// official name, F32 or F16 (or I8: int8 weights, engine/weights/int8_weights.hpp, which
// only this engine reads), and the config in the `config` metadata, so
// `--model FILE` gives the same network as `--random-weights` (bit for bit with F32) and
// the official code can load it. Tensors are generated one at a time while the file is
// written, so the released model (4.4 GiB in F32) is never held in memory. Refuses to
// replace an existing file unless `overwrite`; a failed write leaves nothing behind.
RandomWeightsFile write_random_weights(const ModelConfig& config, uint64_t seed, DType dtype, const std::string& path,
                                       bool overwrite);

}  // namespace longstream::weights
