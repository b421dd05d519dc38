// longstream view: serves a local page for a finished run folder (cli/viewer/): the merged
// or per-frame clouds of either branch, cameras and trajectory, each frame's previews and the
// run's summary, until Ctrl-C.
#include <chrono>
#include <iostream>
#include <thread>

#include "io/options/args.hpp"
#include "cli/command_registry.hpp"
#include "cli/stop_signal.hpp"
#include "cli/viewer/run_folder_scene.hpp"
#include "cli/viewer/view_options.hpp"
#include "cli/viewer/viewer_server.hpp"

namespace longstream::cli {
namespace {

int run_view(int argc, char** argv) {
  io::ArgParser parser("longstream view",
                   "Serve a local page (three.js, no network needed) showing a finished run: its point clouds\n"
                   "(point head or depth unprojection, all frames or one), cameras and trajectory, each frame's\n"
                   "RGB and depth previews and its summary. Runs until Ctrl-C.");
  parser.positional("OUT", "output folder of longstream run")
      .option("--port", "P", "port (0 = any free port)", false, std::to_string(viewer::kDefaultPort))
      .option("--host", "H", "address to listen on (anything but loopback prints a warning)", false, "127.0.0.1");
  io::ParsedArgs args = parser.parse(argc, argv);
  if (args.positional().size() != 1) throw io::UsageError("give one run output folder", parser.usage());
  viewer::ServerOptions options;
  try {
    options = viewer::server_options("longstream view", args.get("--host", "127.0.0.1"),
                                     args.get("--port", std::to_string(viewer::kDefaultPort)));
  } catch (const std::invalid_argument& e) {
    throw io::UsageError(e.what(), parser.usage());
  }
  auto scene = std::make_shared<viewer::RunFolderScene>(args.positional()[0]);
  viewer::ViewerServer server(scene, viewer::load_three_js(), options);
  StopSignal stop;
  std::cerr << "longstream view: serving " << args.positional()[0] << " at " << server.url() << " (Ctrl-C stops)"
            << std::endl;
  while (!stop.requested()) std::this_thread::sleep_for(std::chrono::milliseconds(100));
  server.stop();
  return 0;
}

CommandRegistration registration("view", "serve a local 3D viewer page for a run's outputs", run_view);

}  // namespace
}  // namespace longstream::cli
