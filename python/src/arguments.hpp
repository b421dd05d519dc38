#pragma once
// Checking Python arguments: one InvalidArgument naming the argument and what is allowed.
#include <pybind11/pybind11.h>

#include <initializer_list>
#include <string>
#include <utility>

namespace longstream::python {

namespace py = pybind11;

// The position of `value` among `allowed`, or InvalidArgument
// "Session: mode must be 'streaming' or 'batch', got 'fast'".
int choice(const std::string& what, const std::string& value, std::initializer_list<const char*> allowed);

// A str or os.PathLike as a path; InvalidArgument for anything else (bytes included).
std::string path_argument(const std::string& what, const py::handle& value);

// The type of `value` as Python names it ("numpy.ndarray", "list").
std::string type_name(const py::handle& value);

}  // namespace longstream::python
