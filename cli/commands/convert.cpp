// longstream convert: the official PyTorch checkpoint (50_longstream.pt) -> the engine's
// safetensors weight file, without Python. See docs/formats.md.
#include <iostream>

#include "cli/args.hpp"
#include "cli/command_registry.hpp"
#include "engine/convert/convert_checkpoint.hpp"

namespace longstream::cli {

namespace {

int run_convert(int argc, char** argv) {
  ArgParser p("longstream convert",
              "Convert an official LongStream PyTorch checkpoint (torch.save zip format) to a safetensors "
              "weight file with the model configuration in its metadata. Nothing in the checkpoint is "
              "executed. The state dict is taken from 'model', else 'state_dict', else the top level; a "
              "'sampler.' prefix is removed.");
  p.option("--checkpoint", "FILE.pt", "PyTorch checkpoint to read", true);
  p.option("--output", "FILE.safetensors", "weight file to write", true);
  p.option("--dtype", "f32|f16", "dtype of the stored weights", false, "f32");
  p.option("--config", "FILE.json", "model config to embed instead of the released one", false,
           "released configs/longstream_infer.yaml");
  p.flag("--force", "replace an existing output file");
  const ParsedArgs a = p.parse(argc, argv);

  convert::ConvertOptions opt;
  opt.checkpoint = a.get("--checkpoint");
  opt.output = a.get("--output");
  opt.config_path = a.get("--config");
  opt.overwrite = a.has("--force");
  const std::string dtype = a.get("--dtype", "f32");
  if (dtype == "f32") opt.dtype = weights::DType::F32;
  else if (dtype == "f16") opt.dtype = weights::DType::F16;
  else throw UsageError("--dtype must be f32 or f16, got '" + dtype + "'", p.usage());

  const convert::ConvertReport report = convert::convert_checkpoint(opt);
  std::cout << "converted " << opt.checkpoint << " -> " << opt.output << " (" << dtype << ")\n" << report.text();
  return 0;
}

const CommandRegistration kRegistration("convert", "convert the official PyTorch checkpoint to safetensors",
                                        run_convert);

}  // namespace
}  // namespace longstream::cli
