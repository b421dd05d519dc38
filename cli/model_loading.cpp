#include "cli/model_loading.hpp"

#include <iostream>

namespace longstream::cli {

void add_model_options(ArgParser& parser) {
  parser.option("--model", "M.safetensors", "model weights (see `longstream convert`)")
      .flag("--random-weights", "deterministic random weights instead of a model file (benchmarks, examples)")
      .option("--config", "tiny|released|FILE.json", "architecture for --random-weights", false, "released")
      .option("--seed", "N", "seed for --random-weights", false, "20240611");
}

LoadedModel load_model(vk::Context& ctx, const ParsedArgs& args, graph::DType dtype, bool quiet) {
  if (args.has("--model") == args.has("--random-weights"))
    throw UsageError("give exactly one of --model FILE and --random-weights", "");
  model::WeightSource source;
  if (args.has("--model")) {
    source.path = args.get("--model");
  } else {
    source.random_config = args.get("--config", "released");
    source.seed = uint64_t(args.get_int("--seed", int64_t(weights::RandomWeights::kDefaultSeed)));
  }
  LoadedModel m = model::load_weights(ctx, source, dtype);
  if (!m.warning.empty() && !quiet) std::cerr << m.warning << "\n";
  if (!quiet) std::cerr << m.weights->summary().line(ctx.device().caps().name) << "\n";
  return m;
}

}  // namespace longstream::cli
