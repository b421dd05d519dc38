#pragma once
// The model configurations the engine knows by name, all written in builtin_configs.cpp:
// ModelConfig::released() (declared with ModelConfig) and tiny_config() here. Look one up
// by name with model::builtin_config().
#include "engine/weights/model_config.hpp"

namespace longstream::weights {

// The small test architecture of the golden reference data: 64 wide, 2-block ViT,
// 24 aggregator layers of 4 heads. Every switch and epsilon is the released one.
ModelConfig tiny_config();

}  // namespace longstream::weights
