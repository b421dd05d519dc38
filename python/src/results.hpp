#pragma once
// longstream.FrameResult: one finished frame with NumPy array attributes that own the C++
// result's vectors (moved, not copied).
#include <pybind11/numpy.h>

#include <vector>

#include "longstream/frame_result.hpp"

namespace longstream::python {

namespace py = pybind11;

struct PyFrameResult {
  int64_t index = 0;
  bool is_keyframe = false;
  int64_t reference = 0;
  int height = 0, width = 0;
  double scale = 0;
  py::array camera_to_world, world_to_camera, intrinsics;  // float64 4x4, 4x4, 3x3
  // None when the session has dense_outputs=False (rgb: also for push_tensor frames).
  py::object depth, depth_confidence, points, points_confidence, rgb;
};

// Needs the GIL. Empties the vectors of `results`.
py::list to_python(std::vector<FrameResult>&& results);

}  // namespace longstream::python
