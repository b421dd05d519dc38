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

}  // namespace longstream::weights
