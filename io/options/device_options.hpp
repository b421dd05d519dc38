#pragma once
// Options every device-using command shares (run, verify, longstream-bench): --device,
// --weights-dtype, --kv-dtype, --kernels, --validation. Declared only here.
#include <string>

#include "io/options/args.hpp"
#include "graph/dtype.hpp"
#include "runtime/device.hpp"

namespace longstream::io {

struct DeviceChoice {
  std::string device;
  graph::DType weights_dtype = graph::DType::F32;
  graph::DType kv_dtype = graph::DType::F32;  // streaming K/V caches
  bool validation = false;
  vk::KernelOverrides kernels;  // --kernels key=value,... (over the LONGSTREAM_* variables)
};

void add_device_options(ArgParser& parser);
DeviceChoice device_choice(const ParsedArgs& args);
// What vk::Context / vk::Device take from the choice.
vk::DeviceOptions device_options(const DeviceChoice& choice);
// Fails before any work when f16 or 8-bit storage is asked for and the device cannot give it.
void check_dtypes_supported(const vk::Device& device, const DeviceChoice& choice);

}  // namespace longstream::io
