#pragma once
// One public-API device and golden model per test process (device creation is slow on
// lavapipe); every test fails if the validation layer reported anything while it ran
// (LONGSTREAM_VALIDATION=1 turns it on in the API's devices too).
#include <gtest/gtest.h>

#include <string>

#include "longstream/longstream.hpp"
#include "tests/support/device_fixture.hpp"
#include "tests/support/golden.hpp"

namespace longstream::testing {

inline Device& api_device() {
  static Device device = Device::open();
  return device;
}

inline Model& golden_model() {
  static Model model = Model::load(api_device(), {.path = golden_path("tiny_weights.safetensors")});
  return model;
}

// Runs `f` and returns the message of the exception of type E it throws (fails otherwise).
template <class E, class F>
std::string message_of(F&& f) {
  try {
    f();
  } catch (const E& e) {
    return e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << "threw another type: " << e.what();
    return "";
  }
  ADD_FAILURE() << "did not throw";
  return "";
}

}  // namespace longstream::testing
