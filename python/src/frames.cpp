// longstream.frames(): the frames `longstream run --input` feeds, from an image folder or a
// video file, as RGB uint8 arrays (the CLI's own listing, decoding and preprocessing).
#include <memory>
#include <mutex>
#include <optional>
#include <string>

#include "io/sources/frame_source.hpp"
#include "longstream/error.hpp"
#include "python/src/arguments.hpp"
#include "python/src/bindings.hpp"
#include "python/src/owned_array.hpp"

namespace longstream::python {

namespace {

struct FrameIterator {
  std::unique_ptr<io::FrameSource> source;  // decodes ahead on its own thread
  std::mutex mutex;                          // next() from several Python threads
  std::string description;
};

py::array next_frame(FrameIterator& it) {
  std::optional<io::Frame> frame;
  {
    py::gil_scoped_release release;
    std::lock_guard<std::mutex> guard(it.mutex);
    if (it.source) frame = it.source->next();
    if (!frame) it.source.reset();  // the end (or an error, raised once): stop the reader
  }
  if (!frame) throw py::stop_iteration();
  preprocess::RgbImage& rgb = frame->rgb;
  return owned_array(std::move(rgb.pixels), {rgb.height, rgb.width, 3});
}

}  // namespace

void bind_frames(py::module_& m) {
  py::class_<FrameIterator>(m, "FrameIterator", "Frames of a folder or video; see longstream.frames().")
      .def("__iter__", [](py::object self) { return self; })
      .def("__next__", &next_frame)
      .def_property_readonly(
          "description", [](const FrameIterator& it) { return it.description; },
          "e.g. 'image folder scene/ (120 frames)'.")
      .def("__repr__", [](const FrameIterator& it) { return "FrameIterator(" + it.description + ")"; });

  m.def(
      "frames",
      [](const py::object& path, int long_side, int stride, int max_frames) {
        if (long_side < 14) throw InvalidArgument("frames: long_side must be at least 14, got " + std::to_string(long_side));
        if (stride < 1) throw InvalidArgument("frames: stride must be at least 1, got " + std::to_string(stride));
        if (max_frames < 0) throw InvalidArgument("frames: max_frames must be >= 0, got " + std::to_string(max_frames));
        io::FrameSourceOptions options;
        options.size = long_side;
        options.stride = size_t(stride);
        options.max_frames = size_t(max_frames);
        const std::string input = path_argument("frames: path", path);
        auto it = std::make_unique<FrameIterator>();
        {
          py::gil_scoped_release release;
          it->source = io::prefetching(io::open_frame_source(input, options));
        }
        it->description = it->source->description();
        return it;
      },
      py::arg("path"), py::arg("long_side") = 518, py::kw_only(), py::arg("stride") = 1, py::arg("max_frames") = 0,
      "The frames `longstream run --input PATH --size LONG_SIDE` feeds the model, as RGB uint8\n"
      "arrays of shape (H, W, 3), already preprocessed (pushing them with the same long_side\n"
      "leaves them unchanged). PATH: an image folder (*.png, else *.jpg, else *.jpeg, sorted by\n"
      "name; or the DIR/images/<camera>/ layout), one image, or a video file. stride: every\n"
      "stride-th frame; max_frames: at most that many (0: all). Raises InvalidArgument naming\n"
      "the file for a missing path, an empty folder or a frame that cannot be decoded.");
}

}  // namespace longstream::python
