#pragma once
// Every failure the public API reports is a longstream::Error (or one of its subclasses):
// a one-line message meant for the user, e.g. "model: weights.safetensors: not a
// safetensors file". Internal exception types never cross this API.
#include <stdexcept>
#include <string>

#include "longstream/export.hpp"

namespace longstream {

class LONGSTREAM_API Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A bad argument: an option out of range, a frame of the wrong size, a missing file.
class LONGSTREAM_API InvalidArgument : public Error {
 public:
  using Error::Error;
};

// The device cannot do what was asked (no Vulkan device, no f16 storage, out of memory).
class LONGSTREAM_API DeviceError : public Error {
 public:
  using Error::Error;
};

}  // namespace longstream
