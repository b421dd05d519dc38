// longstream example: writes a small synthetic image sequence (a textured scene seen by
// a slowly moving camera) to try `longstream run` without data.
#include <cmath>
#include <filesystem>
#include <iostream>
#include <opencv2/imgcodecs.hpp>

#include "io/options/args.hpp"
#include "cli/command_registry.hpp"

namespace longstream::cli {
namespace {

int run_example(int argc, char** argv) {
  io::ArgParser parser("longstream example", "Write a synthetic image sequence (PNG) for trying `longstream run`.");
  parser.option("--output", "DIR", "folder for the images (must not exist or be empty)", true)
      .option("--frames", "N", "number of frames", false, "12")
      .option("--width", "W", "image width", false, "320")
      .option("--height", "H", "image height", false, "96");
  io::ParsedArgs args = parser.parse(argc, argv);
  const std::string dir = args.get("--output");
  const int n = int(args.get_int("--frames", 12)), w = int(args.get_int("--width", 320)), h = int(args.get_int("--height", 96));
  if (n < 1 || w < 14 || h < 14) throw io::UsageError("need at least 1 frame of at least 14x14 pixels", parser.usage());
  namespace fs = std::filesystem;
  if (fs::exists(dir) && !fs::is_empty(dir)) throw std::runtime_error("example folder " + dir + " is not empty");
  fs::create_directories(dir);
  for (int f = 0; f < n; ++f) {
    cv::Mat img(h, w, CV_8UC3);
    const double pan = 3.0 * f, zoom = 1.0 + 0.01 * f;
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        double u = (x + pan - w / 2.0) / zoom, v = (y - h / 2.0) / zoom;
        double ground = y > h / 2 ? 0.5 + 0.5 * std::sin(u * 0.08 + 200.0 / (y - h / 2.0 + 4)) : 0.0;
        double wall = 0.5 + 0.25 * std::sin(u * 0.05) + 0.25 * std::cos(v * 0.11 + u * 0.02);
        double blob = std::exp(-((u - 40) * (u - 40) + (v + 10) * (v + 10)) / 300.0);
        auto px = img.ptr<cv::Vec3b>(y) + x;
        (*px)[2] = cv::saturate_cast<uint8_t>(255 * (y > h / 2 ? 0.3 + 0.4 * ground : 0.6 * wall + 0.4 * blob));
        (*px)[1] = cv::saturate_cast<uint8_t>(255 * (y > h / 2 ? 0.5 * ground + 0.2 : 0.5 * wall));
        (*px)[0] = cv::saturate_cast<uint8_t>(255 * (y > h / 2 ? 0.2 : 0.8 - 0.5 * wall + 0.3 * blob));
      }
    char name[32];
    std::snprintf(name, sizeof name, "frame_%04d.png", f);
    if (!cv::imwrite((fs::path(dir) / name).string(), img)) throw std::runtime_error("cannot write " + dir);
  }
  std::cout << "wrote " << n << " frames (" << w << "x" << h << ") to " << dir << "\n";
  return 0;
}

CommandRegistration registration("example", "write a synthetic image sequence to try `run` on", run_example);

}  // namespace
}  // namespace longstream::cli
