#pragma once
// --model FILE | --random-weights [--config NAME|FILE], shared by run and the benchmarks.
#include "cli/args.hpp"
#include "engine/model/weight_source.hpp"

namespace longstream::cli {

void add_model_options(ArgParser& parser);

using LoadedModel = model::LoadedWeights;

// Prints the one-line load summary (and the unused-keys warning) unless quiet.
LoadedModel load_model(vk::Context& ctx, const ParsedArgs& args, graph::DType dtype, bool quiet);

}  // namespace longstream::cli
