#pragma once
// The `longstream convert` operation: official PyTorch checkpoint -> the engine's
// safetensors weight file, with the model config in the metadata.
//
//   ConvertOptions opt;
//   opt.checkpoint = "50_longstream.pt"; opt.output = "longstream.safetensors";
//   ConvertReport report = convert_checkpoint(opt);     // throws on any problem
//   std::cout << report.text();
#include <cstdint>
#include <string>
#include <vector>

#include "engine/weights/safetensors.hpp"

namespace longstream::convert {

struct ConvertOptions {
  std::string checkpoint;
  std::string output;
  weights::DType dtype = weights::DType::F32;  // F32, F16 or I8 (int8 weights: engine/weights/int8_weights.hpp)
  std::string config_path;                     // empty: the released configuration
  bool overwrite = false;
};

struct ConvertReport {
  std::string state_dict_source;              // "model", "state_dict" or "top level"
  bool stripped_sampler_prefix = false;
  size_t tensors_written = 0;
  int64_t parameters = 0;
  uint64_t bytes = 0;                         // data block of the output
  std::vector<std::string> ignored;           // checkpoint entries the model does not have
  std::vector<std::string> missing;           // model tensors absent from the checkpoint (never-read ones only)
  std::string text() const;                   // human-readable, one fact per line
};

// Throws CheckpointError / ConfigError / SafetensorsError with a one-line message.
// Nothing is written unless every tensor the network reads is present with the
// right shape; an existing output is replaced only with `overwrite`.
ConvertReport convert_checkpoint(const ConvertOptions& options);

}  // namespace longstream::convert
