// longstream.Model: weights from a file or deterministic random weights, on a Device.
#include "longstream/model.hpp"
#include "python/src/arguments.hpp"
#include "python/src/bindings.hpp"
#include "python/src/handles.hpp"

namespace longstream::python {

void bind_model(py::module_& m) {
  py::class_<ModelHandle>(m, "Model",
                          "The network's weights on a device.\n\n"
                          "path: a weight file (`longstream convert`, or safetensors with the official names);\n"
                          "random_config: with no path, 'tiny', 'released' or a config .json file, for\n"
                          "deterministic random weights (seed); weights: 'f32' or 'f16' on the device.\n"
                          "Raises InvalidArgument for a missing or malformed file or config, DeviceError\n"
                          "when the weights do not fit or the device has no f16.")
      .def(py::init([](const py::object& device, const py::object& path, const py::object& random_config,
                       uint64_t seed, const std::string& weights) {
             if (!py::isinstance<DeviceHandle>(device))
               throw InvalidArgument("Model: device must be a longstream.Device, got " + type_name(device));
             const DeviceHandle& d = device.cast<const DeviceHandle&>();
             ModelOptions options;
             if (!path.is_none()) options.path = path_argument("Model: path", path);
             if (!random_config.is_none()) options.random_config = path_argument("Model: random_config", random_config);
             if (path.is_none() == random_config.is_none())
               throw InvalidArgument("Model: give exactly one of path (a weight file) and random_config");
             options.seed = seed;
             options.weights = choice("Model: weights", weights, {"f32", "f16"}) == 0 ? Precision::F32 : Precision::F16;
             Model model = without_gil(d.lock, [&] { return Model::load(d.device, options); });
             return ModelHandle{std::move(model), d.lock, device};
           }),
           py::arg("device"), py::arg("path") = py::none(), py::kw_only(), py::arg("random_config") = py::none(),
           py::arg("seed") = uint64_t{20240611}, py::arg("weights") = "f32")
      .def_property_readonly(
          "description", [](const ModelHandle& h) { return h.model.description(); },
          "'FILE (N tensors)' or 'random weights (tiny, seed S)'.")
      .def_property_readonly(
          "device", [](const ModelHandle& h) { return h.device; }, "The Device the weights are on.")
      .def("__repr__", [](const ModelHandle& h) { return "Model(" + h.model.description() + ")"; });
}

}  // namespace longstream::python
