// longstream.Session: push frames (NumPy arrays), get FrameResults; the GIL is released
// while the device works.
#include <climits>
#include <memory>

#include "longstream/session.hpp"
#include "python/src/arguments.hpp"
#include "python/src/bindings.hpp"
#include "python/src/handles.hpp"
#include "python/src/results.hpp"

namespace longstream::python {

namespace {

struct SessionHandle {
  std::unique_ptr<Session> session;
  DeviceLock lock;
  py::object model;  // the Python Model, for Session.model

  SessionHandle(std::unique_ptr<Session> s, DeviceLock l, py::object m)
      : session(std::move(s)), lock(std::move(l)), model(std::move(m)) {}
  SessionHandle(SessionHandle&&) = default;
  // Frees the session's device memory, which must not overlap another thread's device work.
  ~SessionHandle() {
    if (!lock) return;  // moved from
    std::lock_guard<std::mutex> guard(*lock);
    session.reset();
  }
};

// A query while another thread may be pushing into the same device.
template <typename Query>
auto locked(const SessionHandle& s, Query&& query) {
  return without_gil(s.lock, std::forward<Query>(query));
}

std::string shape_text(const py::array& a) {
  std::string s = "(";
  for (py::ssize_t i = 0; i < a.ndim(); ++i) s += (i ? ", " : "") + std::to_string(a.shape(i));
  return s + (a.ndim() == 1 ? ",)" : ")");
}

std::string dtype_text(const py::array& a) { return py::str(a.dtype()).cast<std::string>(); }

int side(const char* what, py::ssize_t n) {
  if (n <= 0 || n > INT_MAX) throw InvalidArgument(std::string(what) + ": an image side of " + std::to_string(n));
  return int(n);
}

py::array as_array(const char* what, const char* expected, const py::object& value) {
  if (!py::isinstance<py::array>(value))
    throw InvalidArgument(std::string(what) + " must be a numpy.ndarray, " + expected + ", got " + type_name(value));
  return py::reinterpret_borrow<py::array>(value);
}

py::list push_rgb(SessionHandle& s, const py::object& value) {
  const char* what = "Session.push: rgb";
  const char* expected = "uint8 with shape (H, W, 3)";
  py::array a = as_array(what, expected, value);
  if (!py::isinstance<py::array_t<uint8_t>>(a) || a.ndim() != 3 || a.shape(2) != 3)
    throw InvalidArgument(std::string(what) + " must be " + expected + ", got " + dtype_text(a) + " with shape " +
                          shape_text(a));
  const int height = side(what, a.shape(0)), width = side(what, a.shape(1));
  // Rows may lie any distance apart; the pixels of a row must be packed RGB. Otherwise
  // (a column slice, a channel flip, rows upside down) one C-contiguous copy.
  if (!(a.strides(2) == 1 && a.strides(1) == 3 && (height == 1 || a.strides(0) >= 3 * py::ssize_t(width))))
    a = py::array_t<uint8_t, py::array::c_style>::ensure(a);
  const int64_t stride = height == 1 ? 3 * int64_t(width) : int64_t(a.strides(0));
  const auto* pixels = static_cast<const uint8_t*>(a.data());
  auto results = without_gil(s.lock, [&] { return s.session->push_rgb(pixels, width, height, stride); });
  return to_python(std::move(results));
}

py::list push_tensor(SessionHandle& s, const py::object& value) {
  const char* what = "Session.push_tensor: chw";
  const char* expected = "float32 with shape (3, H, W)";
  py::array a = as_array(what, expected, value);
  if (!py::isinstance<py::array_t<float>>(a) || a.ndim() != 3 || a.shape(0) != 3)
    throw InvalidArgument(std::string(what) + " must be " + expected + ", got " + dtype_text(a) + " with shape " +
                          shape_text(a));
  const int height = side(what, a.shape(1)), width = side(what, a.shape(2));
  auto chw = py::array_t<float, py::array::c_style>::ensure(a);  // no copy when already contiguous
  const float* data = chw.data();
  auto results = without_gil(s.lock, [&] { return s.session->push_tensor(data, height, width); });
  return to_python(std::move(results));
}

}  // namespace

void bind_session(py::module_& m) {
  py::class_<SessionHandle>(m, "Session",
                            "A sequence run frame by frame with one of the official procedures.\n\n"
                            "mode: 'streaming' (each frame returned by its own push) or 'batch' (whole\n"
                            "chunks of `window` frames, the rest from finish()); attention: 'causal' or\n"
                            "'window'; refresh: keyframes per segment (0: never); max_cache_frames: streaming\n"
                            "causal cache capacity without refresh (0: 64); kv_cache: 'f32' or 'f16';\n"
                            "dense_outputs=False: poses, intrinsics and scale only; long_side: push()'s\n"
                            "preprocessing (the CLI's --size). Defaults are the official release's.\n"
                            "Raises InvalidArgument naming the first bad option.")
      .def(py::init([](const py::object& model, const std::string& mode, const std::string& attention, int window,
                       int keyframe_stride, int refresh, int max_cache_frames, const std::string& kv_cache,
                       bool dense_outputs, int long_side) {
             if (!py::isinstance<ModelHandle>(model))
               throw InvalidArgument("Session: model must be a longstream.Model, got " + type_name(model));
             const ModelHandle& h = model.cast<const ModelHandle&>();
             SessionOptions o;
             o.mode = choice("Session: mode", mode, {"streaming", "batch"}) == 0 ? Mode::Streaming : Mode::BatchRefresh;
             o.attention =
                 choice("Session: attention", attention, {"causal", "window"}) == 0 ? Attention::Causal : Attention::Window;
             o.window = window;
             o.keyframe_stride = keyframe_stride;
             o.refresh = refresh;
             o.max_cache_frames = max_cache_frames;
             o.kv_cache = choice("Session: kv_cache", kv_cache, {"f32", "f16"}) == 0 ? Precision::F32 : Precision::F16;
             o.dense_outputs = dense_outputs;
             o.long_side = long_side;
             auto session = without_gil(h.lock, [&] { return std::make_unique<Session>(h.model, o); });
             return SessionHandle(std::move(session), h.lock, model);
           }),
           py::arg("model"), py::kw_only(), py::arg("mode") = "streaming", py::arg("attention") = "causal",
           py::arg("window") = 48, py::arg("keyframe_stride") = 8, py::arg("refresh") = 4,
           py::arg("max_cache_frames") = 0, py::arg("kv_cache") = "f32", py::arg("dense_outputs") = true,
           py::arg("long_side") = 518)
      .def("push", &push_rgb, py::arg("rgb"),
           "Push an RGB image (uint8, shape (H, W, 3)), preprocessed as `longstream run` does\n"
           "(long side to long_side, sides snapped to multiples of 14). Rows may be strided\n"
           "(a row slice of a larger image is read in place); other layouts are copied once.\n"
           "Returns the list of FrameResults that became final.")
      .def("push_tensor", &push_tensor, py::arg("chw"),
           "Push a preprocessed image: float32 [3, H, W] in [0, 1], H and W multiples of 14.\n"
           "Returns the list of FrameResults that became final.")
      .def(
          "finish",
          [](SessionHandle& s) {
            auto results = without_gil(s.lock, [&] { return s.session->finish(); });
            return to_python(std::move(results));
          },
          "After the last frame: the FrameResults still pending. No push is allowed afterwards.")
      .def_property_readonly("frames_pushed",
                             [](const SessionHandle& s) { return locked(s, [&] { return s.session->frames_pushed(); }); })
      .def_property_readonly(
          "height", [](const SessionHandle& s) { return locked(s, [&] { return s.session->height(); }); },
          "Model resolution; 0 before the first push.")
      .def_property_readonly("width",
                             [](const SessionHandle& s) { return locked(s, [&] { return s.session->width(); }); })
      .def_property_readonly(
          "device_bytes", [](const SessionHandle& s) { return locked(s, [&] { return s.session->device_bytes(); }); },
          "Device memory the session holds (caches, activations).")
      .def_property_readonly(
          "model", [](const SessionHandle& s) { return s.model; }, "The Model this session runs.")
      .def("__repr__", [](const SessionHandle& s) {
        return locked(s, [&] {
          return "Session(frames_pushed=" + std::to_string(s.session->frames_pushed()) + ", size=" +
                 std::to_string(s.session->width()) + "x" + std::to_string(s.session->height()) + ")";
        });
      });
}

}  // namespace longstream::python
