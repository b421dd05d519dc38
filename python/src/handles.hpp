#pragma once
// What the Python objects hold. The C++ API allows one thread at a time per Device (and
// everything made from it); Python threads run while the device works (the GIL is
// released), so every call into a device's objects takes that device's lock, after
// releasing the GIL and before taking it back (so a thread waiting for the lock never
// holds the GIL against the thread that has it).
#include <pybind11/pybind11.h>

#include <memory>
#include <mutex>
#include <utility>

#include "longstream/device.hpp"
#include "longstream/model.hpp"

namespace longstream::python {

namespace py = pybind11;

using DeviceLock = std::shared_ptr<std::mutex>;

struct DeviceHandle {
  Device device;
  DeviceLock lock;
};

struct ModelHandle {
  Model model;
  DeviceLock lock;
  py::object device;  // the Python Device, for Model.device

  ModelHandle(Model m, DeviceLock l, py::object d) : model(std::move(m)), lock(std::move(l)), device(std::move(d)) {}
  ModelHandle(ModelHandle&&) = default;
  // The weights may be freed here, which must not overlap another thread's device work.
  ~ModelHandle() {
    if (!lock) return;  // moved from
    std::lock_guard<std::mutex> guard(*lock);
    Model last = std::move(model);
  }
};

// Runs `work` without the GIL, holding the device's lock.
template <typename Work>
auto without_gil(const DeviceLock& lock, Work&& work) {
  py::gil_scoped_release release;
  std::lock_guard<std::mutex> guard(*lock);
  return std::forward<Work>(work)();
}

}  // namespace longstream::python
