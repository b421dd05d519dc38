// Camera poses of an image sequence through the installed longstream-vk library: reads
// binary PPM frames, pushes them into a session and prints each finished frame as one JSON
// line, {"frame", "keyframe", "c2w" (4x4, row-major), "intrinsics" (fx, fy, cx, cy)}, in the
// units and conventions of `longstream run --results` (docs/api.md).
//
//   poses_from_images (--model M.safetensors | --random-weights CONFIG) [--mode streaming|batch]
//                     [--keyframe-stride N] [--refresh N] [--size N] [--device D] FRAME.ppm...
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include <longstream/longstream.hpp>

#include "ppm_image.hpp"

namespace {

int usage(const char* why) {
  std::fprintf(stderr,
               "poses_from_images: %s\nusage: poses_from_images (--model FILE | --random-weights CONFIG) "
               "[--mode streaming|batch] [--keyframe-stride N] [--refresh N] [--size N] [--device D] FRAME.ppm...\n",
               why);
  return 2;
}

void print(const longstream::FrameResult& f) {
  std::printf("{\"frame\": %lld, \"keyframe\": %s, \"c2w\": [", static_cast<long long>(f.index),
              f.is_keyframe ? "true" : "false");
  for (int r = 0; r < 4; ++r) {
    std::printf("%s[", r ? ", " : "");
    for (int c = 0; c < 4; ++c) std::printf("%s%.17g", c ? ", " : "", f.camera_to_world[4 * r + c]);
    std::printf("]");
  }
  std::printf("], \"intrinsics\": [%.17g, %.17g, %.17g, %.17g]}\n", f.intrinsics[0], f.intrinsics[4], f.intrinsics[2],
              f.intrinsics[5]);
}

}  // namespace

int main(int argc, char** argv) {
  longstream::DeviceOptions device_options;
  longstream::ModelOptions model_options;
  longstream::SessionOptions session_options;
  session_options.dense_outputs = false;  // poses only
  std::vector<std::string> frames;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    const bool has_value = i + 1 < argc;
    if (arg.rfind("--", 0) == 0 && !has_value) return usage((arg + " needs a value").c_str());
    if (arg == "--model") model_options.path = argv[++i];
    else if (arg == "--random-weights") model_options.random_config = argv[++i];
    else if (arg == "--device") device_options.device = argv[++i];
    else if (arg == "--keyframe-stride") session_options.keyframe_stride = std::atoi(argv[++i]);
    else if (arg == "--refresh") session_options.refresh = std::atoi(argv[++i]);
    else if (arg == "--size") session_options.long_side = std::atoi(argv[++i]);
    else if (arg == "--mode") {
      const std::string mode = argv[++i];
      if (mode == "streaming") session_options.mode = longstream::Mode::Streaming;
      else if (mode == "batch") session_options.mode = longstream::Mode::BatchRefresh;
      else return usage("--mode must be streaming or batch");
    } else if (arg.rfind("--", 0) == 0) {
      return usage(("unknown option " + arg).c_str());
    } else {
      frames.push_back(arg);
    }
  }
  if (frames.empty()) return usage("no frames given");
  try {
    longstream::Device device = longstream::Device::open(device_options);
    longstream::Model model = longstream::Model::load(device, model_options);
    longstream::Session session(model, session_options);
    std::fprintf(stderr, "longstream-vk %s on %s, %s\n", longstream::version(), device.info().name.c_str(),
                 model.description().c_str());
    for (const std::string& path : frames) {
      const PpmImage image = read_ppm(path);
      for (const auto& f : session.push_rgb(image.rgb.data(), image.width, image.height)) print(f);
    }
    for (const auto& f : session.finish()) print(f);
  } catch (const longstream::Error& e) {  // the library's one-line message
    std::fprintf(stderr, "poses_from_images: %s\n", e.what());
    return 1;
  } catch (const std::runtime_error& e) {  // a PPM file that cannot be read
    std::fprintf(stderr, "poses_from_images: %s\n", e.what());
    return 1;
  }
  return 0;
}
