#pragma once
// --model FILE | --random-weights [--config NAME|FILE], shared by run and the benchmarks.
#include <memory>
#include <string>

#include "cli/args.hpp"
#include "engine/model/device_weights.hpp"
#include "engine/weights/safetensors.hpp"

namespace longstream::cli {

void add_model_options(ArgParser& parser);

struct LoadedModel {
  std::unique_ptr<weights::SafetensorsFile> file;  // kept mapped while weights upload
  std::unique_ptr<model::DeviceWeights> weights;
  std::string description;  // for summary.json
};

// Prints the one-line load summary (and the unused-keys warning) unless quiet.
LoadedModel load_model(vk::Context& ctx, const ParsedArgs& args, graph::DType dtype, bool quiet);

}  // namespace longstream::cli
