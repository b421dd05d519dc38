// longstream.Device, longstream.DeviceInfo, longstream.list_devices().
#include <pybind11/stl.h>

#include "longstream/device.hpp"
#include "python/src/arguments.hpp"
#include "python/src/bindings.hpp"
#include "python/src/handles.hpp"

namespace longstream::python {

namespace {

std::string info_repr(const DeviceInfo& d) {
  return "DeviceInfo(index=" + std::to_string(d.index) + ", name='" + d.name + "', type='" + d.type + "', f16=" +
         (d.f16 ? "True" : "False") + ", cooperative_matrix=" + (d.cooperative_matrix ? "True" : "False") + ")";
}

// `device` may be an index (int) or a name substring (str).
std::string device_selector(const py::handle& device) {
  if (py::isinstance<py::bool_>(device)) throw InvalidArgument("Device: device must be an int index or a str, got bool");
  if (py::isinstance<py::int_>(device)) {
    const long long index = device.cast<long long>();
    if (index < 0) throw InvalidArgument("Device: device index must be >= 0, got " + std::to_string(index));
    return std::to_string(index);
  }
  if (py::isinstance<py::str>(device)) return device.cast<std::string>();
  throw InvalidArgument("Device: device must be an int index or a str, got " + type_name(device));
}

}  // namespace

void bind_device(py::module_& m) {
  py::class_<DeviceInfo>(m, "DeviceInfo", "A Vulkan device as the loader reports it.")
      .def_readonly("index", &DeviceInfo::index, "Index as list_devices() numbers it (Device(device=index)).")
      .def_readonly("name", &DeviceInfo::name)
      .def_readonly("type", &DeviceInfo::type, "'discrete', 'integrated', 'virtual', 'cpu' or 'other'.")
      .def_readonly("driver", &DeviceInfo::driver, "Driver name and version.")
      .def_readonly("memory_bytes", &DeviceInfo::memory_bytes, "Largest device-local heap.")
      .def_readonly("f16", &DeviceInfo::f16, "16-bit storage and f16 arithmetic (weights='f16', kv_cache='f16').")
      .def_readonly("cooperative_matrix", &DeviceInfo::cooperative_matrix)
      .def("__repr__", &info_repr);

  m.def(
      "list_devices", [] {
        py::gil_scoped_release release;
        return list_devices();
      },
      "Every Vulkan device the loader reports, as DeviceInfo; empty (not an error) when there is none.");

  py::class_<DeviceHandle>(m, "Device",
                           "A Vulkan device. Models and sessions made from it keep it open.\n\n"
                           "device: index (int) or case-insensitive name substring (str); '' picks\n"
                           "LONGSTREAM_DEVICE if set, else discrete > integrated > virtual > CPU.\n"
                           "validation: the Khronos validation layer (also LONGSTREAM_VALIDATION=1).\n"
                           "kernels: the CLI's --kernels value, 'key=value,...'.\n"
                           "Raises DeviceError when no device matches or it cannot be created.")
      .def(py::init([](const py::object& device, bool validation, const std::string& kernels) {
             DeviceOptions options{.device = device_selector(device), .validation = validation, .kernels = kernels};
             py::gil_scoped_release release;
             return DeviceHandle{Device::open(options), std::make_shared<std::mutex>()};
           }),
           py::arg("device") = "", py::arg("validation") = false, py::arg("kernels") = "")
      .def_property_readonly(
          "info", [](const DeviceHandle& d) { return d.device.info(); }, "This device's DeviceInfo.")
      .def_property_readonly(
          "kernel_policy", [](const DeviceHandle& d) { return d.device.kernel_policy(); },
          "The kernel policy in effect, as `longstream devices` prints it.")
      .def("__repr__", [](const DeviceHandle& d) {
        const DeviceInfo info = d.device.info();
        return "Device(" + std::to_string(info.index) + ": '" + info.name + "', " + info.type + ")";
      });
}

}  // namespace longstream::python
