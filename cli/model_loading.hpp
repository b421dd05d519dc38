#pragma once
// --model FILE | --random-weights [--config NAME|FILE], shared by run and the benchmarks.
#include "engine/model/weight_source.hpp"
#include "io/options/args.hpp"

namespace longstream::cli {

void add_model_options(io::ArgParser& parser);

using LoadedModel = model::LoadedWeights;

// The weights the options name (io::UsageError unless exactly one of --model and
// --random-weights is given).
model::WeightSource weight_source(const io::ParsedArgs& args);

// Prints the one-line load summary (and the unused-keys warning) unless quiet.
LoadedModel load_model(vk::Context& ctx, const model::WeightSource& source, graph::DType dtype, bool quiet);

}  // namespace longstream::cli
