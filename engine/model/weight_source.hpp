#pragma once
// Where the network's weights come from: a weight file or deterministic random weights of
// a configuration. One loader for `longstream run` and the public API (engine/api/).
#include <cstdint>
#include <memory>
#include <string>

#include "engine/model/device_weights.hpp"
#include "engine/weights/random_weights.hpp"
#include "engine/weights/safetensors.hpp"

namespace longstream::model {

struct WeightSource {
  std::string path;           // weight file; empty: random weights
  std::string random_config;  // "tiny", "released" or a config JSON file (random weights)
  uint64_t seed = weights::RandomWeights::kDefaultSeed;
};

struct LoadedWeights {
  std::unique_ptr<weights::SafetensorsFile> file;  // kept mapped while the weights upload
  std::unique_ptr<DeviceWeights> weights;
  std::string description;  // the path, or "random weights (CONFIG, seed S)"
  std::string warning;      // the weight file's unused-keys warning, or empty
};

// Opens and binds the file (SafetensorsError, MappedFileError, WeightError) or builds the
// configuration (std::invalid_argument), then uploads. Exactly one of path and
// random_config must be set (std::invalid_argument).
LoadedWeights load_weights(vk::Context& ctx, const WeightSource& source, graph::DType matrix_dtype);

}  // namespace longstream::model
