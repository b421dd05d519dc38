// `import longstream`: the public C++ API (include/longstream/) for Python, NumPy arrays in
// and out. docs/api.md, "Python".
#include "longstream/version.hpp"
#include "python/src/bindings.hpp"

PYBIND11_MODULE(longstream, m) {
  namespace lp = longstream::python;
  m.doc() =
      "LongStream streaming visual geometry on any Vulkan device.\n\n"
      "    device = longstream.Device()\n"
      "    model = longstream.Model(device, 'longstream.safetensors')\n"
      "    session = longstream.Session(model, mode='streaming')\n"
      "    for rgb in longstream.frames('scene/'):\n"
      "        for result in session.push(rgb): print(result.index, result.camera_to_world)\n"
      "    for result in session.finish(): ...\n";
  m.attr("__version__") = longstream::version();
  lp::bind_errors(m);
  lp::bind_device(m);
  lp::bind_model(m);
  lp::bind_results(m);
  lp::bind_session(m);
  lp::bind_frames(m);
}
