#pragma once
// The pieces of the `longstream` Python module, one file each (module.cpp calls them in
// order: errors first, so that every later binding can raise them).
#include <pybind11/pybind11.h>

namespace longstream::python {

namespace py = pybind11;

void bind_errors(py::module_& m);   // errors.cpp: Error, InvalidArgument, DeviceError
void bind_device(py::module_& m);   // device.cpp: Device, DeviceInfo, list_devices
void bind_model(py::module_& m);    // model.cpp: Model
void bind_results(py::module_& m);  // results.cpp: FrameResult, depth_points
void bind_session(py::module_& m);  // session.cpp: Session
void bind_frames(py::module_& m);   // frames.cpp: frames(), FrameIterator

}  // namespace longstream::python
