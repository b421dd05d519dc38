// run, eval, export, example and view in a build without OpenCV (-DLONGSTREAM_WITH_OPENCV=OFF): each is
// listed and answers with one clear error, so a user of such a build (the device bundle,
// benchmarks/device/bundle.sh) learns why the command is missing instead of "unknown".
#include <iostream>

#include "cli/command_registry.hpp"

namespace longstream::cli {
namespace {

CommandFn unavailable(const std::string& name, const std::string& needs) {
  return [name, needs](int, char**) {
    std::cerr << "longstream " << name << ": this build has no image support (configured with "
              << "-DLONGSTREAM_WITH_OPENCV=OFF): " << needs << " needs OpenCV. Build with the default "
              << "-DLONGSTREAM_WITH_OPENCV=ON for it; this build has devices, verify and convert.\n";
    return 2;
  };
}

const CommandRegistration kRun("run", "(not in this build: needs OpenCV for images and video)",
                               unavailable("run", "reading images and video"));
const CommandRegistration kEval("eval", "(not in this build: needs OpenCV for the trajectory plot)",
                                unavailable("eval", "the trajectory plot"));
const CommandRegistration kExport("export", "(not in this build: needs OpenCV for images)",
                                  unavailable("export", "reading and writing the images"));
const CommandRegistration kView("view", "(not in this build: needs OpenCV for the viewer's previews)",
                                unavailable("view", "the viewer (its image previews)"));
const CommandRegistration kExample("example", "(not in this build: needs OpenCV to write images)",
                                   unavailable("example", "writing the example images"));

}  // namespace
}  // namespace longstream::cli
