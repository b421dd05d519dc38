#pragma once
// Model configurations by name, for --random-weights and --config: "released" (the
// official LongStream release), "tiny" (the small architecture of the golden reference
// data) or a config JSON file. The presets' values are in engine/weights/builtin_configs.cpp.
#include <string>

#include "engine/weights/model_config.hpp"

namespace longstream::model {

// "released", "tiny", or a path to a config JSON file. Throws std::invalid_argument.
weights::ModelConfig builtin_config(const std::string& name_or_path);

}  // namespace longstream::model
