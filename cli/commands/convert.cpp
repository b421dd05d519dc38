// longstream convert: the official PyTorch checkpoint (50_longstream.pt) -> the engine's
// safetensors weight file, without Python; or, with --random-weights, the engine's
// deterministic random weights of a configuration as such a file. See docs/formats.md.
#include <iostream>

#include "io/options/args.hpp"
#include "cli/command_registry.hpp"
#include "engine/convert/convert_checkpoint.hpp"
#include "engine/model/builtin_configs.hpp"
#include "engine/weights/random_weights.hpp"

namespace longstream::cli {

namespace {

int run_convert(int argc, char** argv) {
  io::ArgParser p("longstream convert",
              "Convert an official LongStream PyTorch checkpoint (torch.save zip format) to a safetensors "
              "weight file with the model configuration in its metadata. Nothing in the checkpoint is "
              "executed. The state dict is taken from 'model', else 'state_dict', else the top level; a "
              "'sampler.' prefix is removed.\n"
              "With --random-weights instead, write the engine's deterministic random weights of a "
              "configuration (the values --random-weights gives everywhere, bit for bit in f32) under the "
              "official key names, e.g. for the official code to load the same network.");
  p.option("--checkpoint", "FILE.pt", "PyTorch checkpoint to read");
  p.flag("--random-weights", "write deterministic random weights instead of converting a checkpoint");
  p.option("--output", "FILE.safetensors", "weight file to write", true);
  p.option("--weights-dtype", "f32|f16|int8",
           "dtype of the stored weights (int8: per-channel codes and f32 scales for the matrices "
           "--weights-dtype int8 quantises, f32 for the rest; read only by this engine)",
           false, "f32");
  p.option("--dtype", "f32|f16|int8", "the same as --weights-dtype (its older name)");
  p.option("--config", "released|tiny|FILE.json",
           "with --checkpoint: a model config file to embed instead of the released config; with --random-weights: "
           "the architecture (released, tiny or a config file)",
           false, "released");
  p.option("--seed", "N", "seed for --random-weights", false, std::to_string(weights::RandomWeights::kDefaultSeed));
  p.flag("--force", "replace an existing output file");
  const io::ParsedArgs a = p.parse(argc, argv);
  if (a.has("--checkpoint") == a.has("--random-weights"))
    throw io::UsageError("give exactly one of --checkpoint FILE.pt and --random-weights", p.usage());

  if (a.has("--weights-dtype") && a.has("--dtype"))
    throw io::UsageError("give one of --weights-dtype and --dtype (the same option)", p.usage());
  const std::string dtype = a.has("--dtype") ? a.get("--dtype") : a.get("--weights-dtype", "f32");
  weights::DType out_dtype;
  if (dtype == "f32") out_dtype = weights::DType::F32;
  else if (dtype == "f16") out_dtype = weights::DType::F16;
  else if (dtype == "int8") out_dtype = weights::DType::I8;
  else
    throw io::UsageError(std::string(a.has("--dtype") ? "--dtype" : "--weights-dtype") + " must be f32, f16 or int8, got '" +
                             dtype + "'",
                         p.usage());

  if (a.has("--random-weights")) {
    const std::string config = a.get("--config", "released");
    const long long seed = a.get_int("--seed", int64_t(weights::RandomWeights::kDefaultSeed));
    if (seed < 0) throw io::UsageError("--seed must be at least 0", p.usage());
    weights::ModelConfig cfg;
    try {
      cfg = model::builtin_config(config);
    } catch (const std::invalid_argument& e) {
      throw io::UsageError(e.what(), p.usage());
    }
    const std::string output = a.get("--output");
    const weights::RandomWeightsFile report =
        weights::write_random_weights(cfg, uint64_t(seed), out_dtype, output, a.has("--force"));
    std::cout << "wrote random weights (" << config << ", seed " << seed << ") -> " << output << " (" << dtype
              << ")\ntensors written: " << report.tensors << " (" << report.parameters << " parameters, " << report.bytes
              << " bytes)\n";
    return 0;
  }

  convert::ConvertOptions opt;
  opt.checkpoint = a.get("--checkpoint");
  opt.output = a.get("--output");
  opt.config_path = a.get("--config") == "released" ? "" : a.get("--config");  // "" embeds the released config
  opt.overwrite = a.has("--force");
  opt.dtype = out_dtype;

  const convert::ConvertReport report = convert::convert_checkpoint(opt);
  std::cout << "converted " << opt.checkpoint << " -> " << opt.output << " (" << dtype << ")\n" << report.text();
  return 0;
}

const CommandRegistration kRegistration("convert", "convert the official PyTorch checkpoint (or write random weights) to safetensors",
                                        run_convert);

}  // namespace
}  // namespace longstream::cli
