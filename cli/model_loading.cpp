#include "cli/model_loading.hpp"

#include <iostream>

#include "engine/model/builtin_configs.hpp"
#include "engine/weights/weight_set.hpp"
#include "engine/weights/random_weights.hpp"

namespace longstream::cli {

void add_model_options(ArgParser& parser) {
  parser.option("--model", "M.safetensors", "model weights (see `longstream convert`)")
      .flag("--random-weights", "deterministic random weights instead of a model file (benchmarks, examples)")
      .option("--config", "tiny|released|FILE.json", "architecture for --random-weights", false, "released")
      .option("--seed", "N", "seed for --random-weights", false, "20240611");
}

LoadedModel load_model(vk::Context& ctx, const ParsedArgs& args, graph::DType dtype, bool quiet) {
  LoadedModel m;
  if (args.has("--model") == args.has("--random-weights"))
    throw UsageError("give exactly one of --model FILE and --random-weights", "");
  if (args.has("--model")) {
    const std::string path = args.get("--model");
    m.file = std::make_unique<weights::SafetensorsFile>(weights::SafetensorsFile::open(path));
    auto set = weights::WeightSet::bind(*m.file);
    if (!set.warning().empty() && !quiet) std::cerr << set.warning() << "\n";
    m.weights = std::make_unique<model::DeviceWeights>(ctx, set, dtype);
    m.description = path;
  } else {
    const std::string config = args.get("--config", "released");
    auto cfg = model::builtin_config(config);
    uint64_t seed = uint64_t(args.get_int("--seed", int64_t(weights::RandomWeights::kDefaultSeed)));
    m.weights = std::make_unique<model::DeviceWeights>(ctx, cfg, dtype, seed);
    m.description = "random weights (" + config + ", seed " + std::to_string(seed) + ")";
  }
  if (!quiet) std::cerr << m.weights->summary().line(ctx.device().caps().name) << "\n";
  return m;
}

}  // namespace longstream::cli
