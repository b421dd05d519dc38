// longstream.FrameResult and longstream.depth_points().
#include "python/src/results.hpp"

#include <algorithm>
#include <array>
#include <cstring>
#include <string>

#include "longstream/error.hpp"
#include "python/src/arguments.hpp"
#include "python/src/bindings.hpp"
#include "python/src/owned_array.hpp"

namespace longstream::python {

namespace {

template <size_t N>
py::array matrix(const std::array<double, N>& values, py::ssize_t rows, py::ssize_t cols) {
  py::array_t<double> a({rows, cols});
  std::copy(values.begin(), values.end(), a.mutable_data());
  return a;
}

template <typename T>
py::object dense(std::vector<T>&& values, std::vector<py::ssize_t> shape) {
  if (values.empty()) return py::none();
  return owned_array(std::move(values), std::move(shape));
}

PyFrameResult convert(FrameResult&& r) {
  PyFrameResult p;
  p.index = r.index;
  p.is_keyframe = r.is_keyframe;
  p.reference = r.reference;
  p.height = r.height;
  p.width = r.width;
  p.scale = r.scale;
  p.camera_to_world = matrix(r.camera_to_world, 4, 4);
  p.world_to_camera = matrix(r.world_to_camera, 4, 4);
  p.intrinsics = matrix(r.intrinsics, 3, 3);
  const py::ssize_t h = r.height, w = r.width;
  p.depth = dense(std::move(r.depth), {h, w});
  p.depth_confidence = dense(std::move(r.depth_confidence), {h, w});
  p.points = dense(std::move(r.points), {h, w, 3});
  p.points_confidence = dense(std::move(r.points_confidence), {h, w});
  p.rgb = dense(std::move(r.rgb), {h, w, 3});
  return p;
}

// The fields depth_points reads, back into a C++ FrameResult (depth copied once).
FrameResult for_unprojection(const PyFrameResult& p) {
  FrameResult r;
  r.index = p.index;
  r.height = p.height;
  r.width = p.width;
  auto copy_matrix = [](const py::array& a, auto& out) {
    auto m = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(a);
    if (!m || size_t(m.size()) != out.size()) throw InvalidArgument("depth_points: the frame's matrices were changed");
    std::copy(m.data(), m.data() + m.size(), out.begin());
  };
  copy_matrix(p.camera_to_world, r.camera_to_world);
  copy_matrix(p.world_to_camera, r.world_to_camera);
  copy_matrix(p.intrinsics, r.intrinsics);
  if (!p.depth.is_none()) {
    auto d = py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(p.depth);
    if (!d || d.size() != py::ssize_t(p.height) * p.width)
      throw InvalidArgument("depth_points: the frame's depth is not " + std::to_string(p.height) + "x" +
                            std::to_string(p.width));
    r.depth.assign(d.data(), d.data() + d.size());
  }
  return r;
}

std::string repr(const PyFrameResult& p) {
  return "FrameResult(index=" + std::to_string(p.index) + ", is_keyframe=" + (p.is_keyframe ? "True" : "False") +
         ", reference=" + std::to_string(p.reference) + ", size=" + std::to_string(p.width) + "x" +
         std::to_string(p.height) + ", dense=" + (p.depth.is_none() ? "False" : "True") + ")";
}

}  // namespace

py::list to_python(std::vector<FrameResult>&& results) {
  py::list out;
  for (FrameResult& r : results) out.append(py::cast(convert(std::move(r))));
  results.clear();
  return out;
}

void bind_results(py::module_& m) {
  py::class_<PyFrameResult>(m, "FrameResult",
                            "One finished frame, with the values `longstream run` writes for it.\n"
                            "Matrices are float64 and row-major; world is the first frame's camera.")
      .def_readonly("index", &PyFrameResult::index, "0-based, in push order.")
      .def_readonly("is_keyframe", &PyFrameResult::is_keyframe)
      .def_readonly("reference", &PyFrameResult::reference,
                    "The keyframe this frame's pose was predicted against.")
      .def_readonly("height", &PyFrameResult::height, "Model resolution (after preprocessing).")
      .def_readonly("width", &PyFrameResult::width)
      .def_readonly("scale", &PyFrameResult::scale, "The scale head's metric scale.")
      .def_readonly("camera_to_world", &PyFrameResult::camera_to_world, "4x4 float64.")
      .def_readonly("world_to_camera", &PyFrameResult::world_to_camera, "4x4 float64 (the CLI's abs_pose.txt).")
      .def_readonly("intrinsics", &PyFrameResult::intrinsics,
                    "3x3 float64 K in model pixels, (cx, cy) = (W/2, H/2).")
      .def_readonly("depth", &PyFrameResult::depth, "HxW float32 metric depth; None without dense outputs.")
      .def_readonly("depth_confidence", &PyFrameResult::depth_confidence, "HxW float32; None without dense outputs.")
      .def_readonly("points", &PyFrameResult::points,
                    "HxWx3 float32 world points from the point head; None without dense outputs.")
      .def_readonly("points_confidence", &PyFrameResult::points_confidence,
                    "HxW float32; None without dense outputs.")
      .def_readonly("rgb", &PyFrameResult::rgb,
                    "HxWx3 uint8 model input; None without dense outputs and for push_tensor frames.")
      .def("__repr__", &repr);

  m.def(
      "depth_points",
      [](const PyFrameResult& frame) {
        const FrameResult r = for_unprojection(frame);
        std::vector<float> points;
        {
          py::gil_scoped_release release;  // host work only: no device lock needed
          points = depth_points(r);
        }
        return owned_array(std::move(points), {r.height, r.width, 3});
      },
      py::arg("frame"),
      "The frame's depth unprojected through its intrinsics and camera_to_world: HxWx3 float32\n"
      "world points, as the CLI's points/dpt_unproj outputs. InvalidArgument without depth.");
}

}  // namespace longstream::python
