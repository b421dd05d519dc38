#pragma once
// Model configurations the engine knows by name, for --random-weights: "released"
// (the official LongStream release) and "tiny" (the small test architecture of the
// golden reference data: 64 wide, 2-block ViT, 24 aggregator layers of 4 heads).
#include <string>

#include "engine/weights/model_config.hpp"

namespace longstream::model {

// "released", "tiny", or a path to a config JSON file. Throws std::invalid_argument.
weights::ModelConfig builtin_config(const std::string& name_or_path);

}  // namespace longstream::model
