#include "engine/model/weight_source.hpp"

#include <stdexcept>

#include "engine/model/builtin_configs.hpp"
#include "engine/weights/weight_set.hpp"

namespace longstream::model {

LoadedWeights load_weights(vk::Context& ctx, const WeightSource& source, graph::DType matrix_dtype) {
  if (source.path.empty() == source.random_config.empty())
    throw std::invalid_argument("give exactly one of a weight file and a random-weights configuration");
  LoadedWeights m;
  if (!source.path.empty()) {
    m.file = std::make_unique<weights::SafetensorsFile>(weights::SafetensorsFile::open(source.path));
    auto set = weights::WeightSet::bind(*m.file);
    m.warning = set.warning();
    m.weights = std::make_unique<DeviceWeights>(ctx, set, matrix_dtype);
    m.description = source.path;
  } else {
    m.weights = std::make_unique<DeviceWeights>(ctx, builtin_config(source.random_config), matrix_dtype, source.seed);
    m.description = "random weights (" + source.random_config + ", seed " + std::to_string(source.seed) + ")";
  }
  return m;
}

}  // namespace longstream::model
