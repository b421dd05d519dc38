// longstream run: reconstructs an image folder or a video, frame by frame, and writes
// the official outputs (poses, depth, points) plus TUM/KITTI trajectories and a summary.
#include <filesystem>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "cli/args.hpp"
#include "cli/command_registry.hpp"
#include "cli/device_options.hpp"
#include "cli/export_options.hpp"
#include "cli/frame_source.hpp"
#include "cli/model_loading.hpp"
#include "cli/outputs/image_files.hpp"
#include "cli/outputs/sequence_writer.hpp"
#include "cli/progress.hpp"
#include "cli/session_options.hpp"
#include "cli/user_frame_inputs.hpp"
#include "engine/stream/frame_session.hpp"
#include "engine/weights/weight_set.hpp"
#include "runtime/context.hpp"

namespace longstream::cli {
namespace {

namespace fs = std::filesystem;

struct PendingFrame {
  std::string stem;
  double timestamp = 0;
  std::vector<uint8_t> rgb;
  UserFrameInputs user;
};

pose::FrameResult to_result(const stream::StreamFrame& f, PendingFrame&& meta, const model::FrameGeometry& geo) {
  pose::FrameResult r;
  r.index = f.index;
  r.stem = std::move(meta.stem);
  r.timestamp = meta.timestamp;
  r.height = int(geo.height);
  r.width = int(geo.width);
  r.rel_pose_enc = f.rel_pose_enc;
  r.w2c = f.w2c;
  r.intrinsics = f.intrinsics;
  r.depth = f.depth;
  r.depth_conf = f.depth_conf;
  r.points_cam = f.points;
  r.points_conf = f.points_conf;
  r.rgb = std::move(meta.rgb);
  meta.user.apply_to(r);
  return r;
}

int run_run(int argc, char** argv) {
  ArgParser parser("longstream run",
                   "Reconstruct camera poses, depth and points from an image folder or a video, streaming\n"
                   "frame by frame. Defaults are the official release's (batch_refresh, causal, stride 8, refresh 4).");
  parser.option("--input", "DIR|VIDEO", "image folder (png, else jpg, else jpeg; or scene/images/<camera>/) or video", true)
      .option("--output", "OUT_DIR", "output folder (refused if not empty, unless --overwrite)", true);
  add_model_options(parser);
  add_procedure_options(parser);
  add_session_options(parser);
  parser.option("--size", "N", "long side before the snap to multiples of 14", false, "518")
      .option("--stride", "N", "use every N-th frame", false, "1")
      .option("--max-frames", "N", "stop after N frames (0 = all)", false, "0")
      .option("--camera", "NAME", "camera folder of the images/<camera>/ layout (default: the first)")
      .flag("--no-frame-points", "do not write per-frame PLY files")
      .flag("--no-videos", "do not write the MP4 previews (images/rgb.mp4, depth/dpt_plasma.mp4)")
      .flag("--save-inputs", "also write each preprocessed frame as inputs/frame_%06d.png")
      .flag("--overwrite", "replace the outputs in a non-empty output folder")
      .flag("--quiet", "no progress line");
  add_point_filter_options(parser);
  add_known_camera_options(parser);
  add_colmap_options(parser, true);
  add_device_options(parser);
  ParsedArgs args = parser.parse(argc, argv);
  DeviceChoice choice = device_choice(args);
  const bool quiet = args.has("--quiet");
  if (args.has("--model") == args.has("--random-weights"))
    throw UsageError("give exactly one of --model FILE and --random-weights", parser.usage());
  const std::string out_dir = args.get("--output");
  if (fs::exists(out_dir) && !fs::is_empty(out_dir) && !args.has("--overwrite"))
    throw std::runtime_error("output folder " + out_dir + " is not empty (use --overwrite to replace its outputs)");
  stream::SessionOptions o = session_options(args);
  o.kv_dtype = choice.kv_dtype;
  const PointFilter filter = point_filter(args);
  const auto colmap = colmap_options(args, args.has("--overwrite"), out_dir);
  if (colmap && !o.dense_outputs) throw UsageError("--colmap needs the depth head (drop --poses-only)", parser.usage());
  UserInputs user(args, quiet);

  // Cheap checks first: a bad model file or input fails before any device work.
  if (args.has("--model")) {
    auto file = weights::SafetensorsFile::open(args.get("--model"));
    weights::WeightSet::bind(file);
  }
  FrameSourceOptions so;
  so.size = int(args.get_int("--size", 518));
  so.stride = size_t(args.get_int("--stride", 1));
  so.max_frames = size_t(args.get_int("--max-frames", 0));
  so.camera = args.get("--camera");
  auto source = prefetching(open_frame_source(args.get("--input"), so));

  vk::Context ctx(device_options(choice));
  check_dtypes_supported(ctx.device(), choice);
  LoadedModel model = load_model(ctx, args, choice.weights_dtype, quiet);

  auto first = source->next();
  if (!first) throw std::runtime_error(args.get("--input") + ": no frames");
  const int64_t H = first->rgb.height, W = first->rgb.width;
  auto session = stream::make_session(ctx, *model.weights, H, W, o);
  const model::FrameGeometry& geo = session->geometry();

  OutputOptions oo;
  oo.overwrite = args.has("--overwrite");
  oo.save_depth = oo.save_depth_previews = o.dense_outputs;
  oo.save_frame_points = o.dense_outputs && !args.has("--no-frame-points");
  oo.save_merged_points = o.dense_outputs;
  oo.save_videos = !args.has("--no-videos");
  oo.point_filter = filter;
  oo.colmap = colmap;
  SequenceWriter writer;
  writer.open(out_dir, oo);
  if (args.has("--save-inputs")) fs::create_directories(fs::path(out_dir) / "inputs");

  Progress progress("longstream run", source->frame_count(), quiet);
  std::map<int64_t, PendingFrame> pending;
  size_t done = 0;
  double gpu_ms = 0;
  auto emit = [&](const std::vector<stream::StreamFrame>& frames) {
    for (const auto& f : frames) {
      auto it = pending.find(f.index);
      writer.add_frame(to_result(f, std::move(it->second), geo));
      pending.erase(it);
      gpu_ms += f.gpu_ms;
      progress.update(++done);
    }
  };
  std::optional<Frame> frame = std::move(first);
  for (; frame; frame = source->next()) {
    if (args.has("--save-inputs")) {
      char name[32];
      std::snprintf(name, sizeof name, "frame_%06zu.png", frame->index);
      cv::Mat rgb(frame->rgb.height, frame->rgb.width, CV_8UC3, frame->rgb.pixels.data()), bgr;
      cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
      if (!cv::imwrite((fs::path(out_dir) / "inputs" / name).string(), bgr))
        throw std::runtime_error("cannot write " + (fs::path(out_dir) / "inputs" / name).string());
    }
    pending[int64_t(frame->index)] = {frame->name, frame->timestamp, rgb8_from_model_input(frame->chw, int(H), int(W)),
                                      user.for_frame(*frame, int(W), int(H))};
    emit(session->push(frame->chw));
  }
  emit(session->finish());
  progress.finish(done);

  nlohmann::json summary;
  summary["device"] = ctx.device().caps().name;
  for (const auto& [key, value] : ctx.device().kernel_policy().fields()) summary["kernels"][key] = value;
  summary["model"] = model.description;
  summary["weights_dtype"] = graph::dtype_name(choice.weights_dtype);
  summary["kv_dtype"] = graph::dtype_name(choice.kv_dtype);
  summary["input"] = source->description();
  summary["settings"] = {{"mode", mode_name(o.mode)},
                         {"attention", attention_name(o.attention)},
                         {"window", o.window},
                         {"keyframe_stride", o.keyframe_stride},
                         {"refresh", o.refresh},
                         {"size", so.size},
                         {"stride", so.stride},
                         {"max_frames", so.max_frames},
                         {"model_input", {{"height", H}, {"width", W}}}};
  user.describe(summary, filter);
  const double wall = progress.elapsed_s();
  summary["frames"] = done;
  summary["timings"] = {{"wall_s", wall}, {"fps", wall > 0 ? double(done) / wall : 0.0}, {"gpu_ms_total", gpu_ms}};
  writer.finish(summary);
  if (!quiet) std::cerr << "wrote " << done << " frames to " << out_dir << "\n";
  return 0;
}

CommandRegistration registration("run", "reconstruct an image folder or a video", run_run);

}  // namespace
}  // namespace longstream::cli
