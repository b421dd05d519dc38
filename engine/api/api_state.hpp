#pragma once
// What the public handles (include/longstream/) hold, and the one translation of the
// engine's exceptions into the public ones. Internal to the library.
#include <memory>
#include <string>

#include "engine/model/device_weights.hpp"
#include "longstream/device.hpp"
#include "longstream/model.hpp"
#include "runtime/context.hpp"

namespace longstream {

struct Device::State {
  explicit State(vk::DeviceOptions options) : ctx(std::move(options)) {}
  vk::Context ctx;
};

struct Model::State {
  Device device;  // first: the weights are released before the device they live on
  std::unique_ptr<model::DeviceWeights> weights;
  std::string description;
};

namespace api {

// Inside a catch block: rethrows the exception in flight as a longstream::Error
// (InvalidArgument for bad input, DeviceError for what the device cannot do), its message
// prefixed by `area` ("model: ..."). A longstream::Error passes unchanged.
[[noreturn]] void rethrow_translated(const char* area);

}  // namespace api
}  // namespace longstream
