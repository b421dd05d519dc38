#pragma once
// NumPy arrays over C++ vectors without copying: the vector moves into a capsule that the
// array keeps as its base, and is freed with the last view of it.
#include <pybind11/numpy.h>

#include <memory>
#include <vector>

namespace longstream::python {

namespace py = pybind11;

template <typename T>
py::array_t<T> owned_array(std::vector<T>&& values, std::vector<py::ssize_t> shape) {
  auto heap = std::make_unique<std::vector<T>>(std::move(values));
  const T* data = heap->data();
  py::capsule owner(heap.get(), [](void* p) { delete static_cast<std::vector<T>*>(p); });
  heap.release();  // the capsule owns it now
  return py::array_t<T>(std::move(shape), data, owner);
}

}  // namespace longstream::python
