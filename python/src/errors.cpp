// longstream.Error (a RuntimeError), longstream.InvalidArgument (also a ValueError) and
// longstream.DeviceError: the C++ API's exception classes, raised with its one-line messages.
#include <exception>

#include "io/sources/frame_source.hpp"
#include "longstream/error.hpp"
#include "python/src/bindings.hpp"

namespace longstream::python {

namespace {

// Owned by the module's attributes for the life of the interpreter.
PyObject* error_type = nullptr;
PyObject* invalid_argument_type = nullptr;
PyObject* device_error_type = nullptr;

PyObject* new_exception(py::module_& m, const char* name, const char* doc, py::tuple bases) {
  const std::string qualified = std::string("longstream.") + name;
  PyObject* type = PyErr_NewExceptionWithDoc(qualified.c_str(), doc, bases.ptr(), nullptr);
  if (!type) throw py::error_already_set();
  m.add_object(name, py::handle(type));  // the module holds the reference
  return type;
}

}  // namespace

void bind_errors(py::module_& m) {
  py::object runtime_error = py::reinterpret_borrow<py::object>(PyExc_RuntimeError);
  py::object value_error = py::reinterpret_borrow<py::object>(PyExc_ValueError);
  error_type = new_exception(m, "Error", "Every failure longstream reports (a RuntimeError).",
                             py::make_tuple(runtime_error));
  py::object error = py::reinterpret_borrow<py::object>(error_type);
  invalid_argument_type = new_exception(
      m, "InvalidArgument",
      "A bad argument: an option out of range, an array of the wrong dtype or shape, a missing file.",
      py::make_tuple(error, value_error));
  device_error_type = new_exception(
      m, "DeviceError", "The device cannot do what was asked (no Vulkan device, no f16 storage, out of memory).",
      py::make_tuple(error));

  py::register_local_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const InvalidArgument& e) {
      PyErr_SetString(invalid_argument_type, e.what());
    } catch (const DeviceError& e) {
      PyErr_SetString(device_error_type, e.what());
    } catch (const Error& e) {
      PyErr_SetString(error_type, e.what());
    } catch (const io::FrameSourceError& e) {  // frames(): a missing folder, a corrupt image
      PyErr_SetString(invalid_argument_type, e.what());
    }
  });
}

}  // namespace longstream::python
