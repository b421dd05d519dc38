#pragma once
// Loading the network onto a device: a converted weight file (`longstream convert`, or a
// safetensors file with the official names) or deterministic random weights.
//
//   longstream::Model model = longstream::Model::load(device, {.path = "longstream.safetensors"});
//   longstream::Model tiny = longstream::Model::load(device, {.random_config = "tiny"});
//
// Ownership: a cheap handle; copies share the weights, which stay on the device while any
// copy or any Session made from it lives. Threading: as the Device it was loaded on.
#include <cstdint>
#include <memory>
#include <string>

#include "longstream/device.hpp"

namespace longstream {

enum class Precision { F32, F16 };

struct ModelOptions {
  std::string path;           // weight file; leave empty to use random weights
  std::string random_config;  // with no path: "tiny", "released" or a config .json file
  uint64_t seed = 20240611;   // random weights' seed (the CLI's default)
  Precision weights = Precision::F32;  // F16 needs a device with DeviceInfo::f16
};

class LONGSTREAM_API Model {
 public:
  // Throws InvalidArgument for a missing or malformed file or config, DeviceError when the
  // weights do not fit or f16 is not supported.
  static Model load(const Device& device, const ModelOptions& options);

  // For summaries: "FILE (N tensors)" or "random weights (tiny, seed S)".
  std::string description() const;
  const Device& device() const;

  struct State;  // internal
  explicit Model(std::shared_ptr<State> state);
  const std::shared_ptr<State>& state() const { return state_; }

 private:
  std::shared_ptr<State> state_;
};

}  // namespace longstream
