#include "python/src/arguments.hpp"

#include "longstream/error.hpp"

namespace longstream::python {

int choice(const std::string& what, const std::string& value, std::initializer_list<const char*> allowed) {
  int i = 0;
  std::string list;
  for (const char* a : allowed) {
    if (value == a) return i;
    list += std::string(i == 0 ? "" : (i + 1 == int(allowed.size()) ? " or " : ", ")) + "'" + a + "'";
    ++i;
  }
  throw InvalidArgument(what + " must be " + list + ", got '" + value + "'");
}

std::string path_argument(const std::string& what, const py::handle& value) {
  if (py::isinstance<py::str>(value)) return value.cast<std::string>();
  py::object fspath = py::module_::import("os").attr("fspath");
  if (py::hasattr(value, "__fspath__")) {
    py::object p = fspath(value);
    if (py::isinstance<py::str>(p)) return p.cast<std::string>();
  }
  throw InvalidArgument(what + " must be a str or os.PathLike path, got " + type_name(value));
}

std::string type_name(const py::handle& value) {
  py::handle type = py::type::handle_of(value);
  const std::string module = py::str(type.attr("__module__"));
  const std::string name = py::str(type.attr("__qualname__"));
  return module == "builtins" ? name : module + "." + name;
}

}  // namespace longstream::python
