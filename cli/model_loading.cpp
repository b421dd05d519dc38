#include "cli/model_loading.hpp"

#include <iostream>

namespace longstream::cli {

void add_model_options(io::ArgParser& parser) {
  parser.option("--model", "M.safetensors", "model weights (see `longstream convert`)")
      .flag("--random-weights", "deterministic random weights instead of a model file (benchmarks, examples)")
      .option("--config", "tiny|released|FILE.json", "architecture for --random-weights", false, "released")
      .option("--seed", "N", "seed for --random-weights", false, "20240611");
}

model::WeightSource weight_source(const io::ParsedArgs& args) {
  if (args.has("--model") == args.has("--random-weights"))
    throw io::UsageError("give exactly one of --model FILE and --random-weights", "");
  model::WeightSource source;
  if (args.has("--model")) {
    source.path = args.get("--model");
  } else {
    source.random_config = args.get("--config", "released");
    source.seed = uint64_t(args.get_int("--seed", int64_t(weights::RandomWeights::kDefaultSeed)));
  }
  return source;
}

LoadedModel load_model(vk::Context& ctx, const model::WeightSource& source, graph::DType dtype, bool quiet) {
  LoadedModel m = model::load_weights(ctx, source, dtype);
  if (!m.warning.empty() && !quiet) std::cerr << m.warning << "\n";
  if (!quiet) std::cerr << m.weights->summary().line(ctx.device().caps().name) << "\n";
  return m;
}

}  // namespace longstream::cli
