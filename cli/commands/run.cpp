// longstream run: reconstructs an image folder, a video, a camera or a network stream,
// frame by frame, and writes the official outputs (poses, depth, points) plus TUM/KITTI
// trajectories and a summary; --results streams each frame's pose as a JSON line.
// SIGINT/SIGTERM stop cleanly after the frame in flight (cli/stop_signal.hpp).
#include <chrono>
#include <filesystem>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "cli/args.hpp"
#include "cli/command_registry.hpp"
#include "cli/dataset/run_dataset_command.hpp"
#include "cli/device_options.hpp"
#include "cli/export_options.hpp"
#include "cli/frame_source.hpp"
#include "cli/latency_stats.hpp"
#include "cli/live_source.hpp"
#include "cli/model_loading.hpp"
#include "cli/outputs/frame_times_file.hpp"
#include "cli/outputs/gap_summary.hpp"
#include "cli/outputs/image_files.hpp"
#include "engine/preprocess/model_input_rgb8.hpp"
#include "cli/outputs/result_line.hpp"
#include "cli/outputs/results_stream.hpp"
#include "cli/outputs/sequence_writer.hpp"
#include "cli/progress.hpp"
#include "cli/session_options.hpp"
#include "cli/stop_signal.hpp"
#include "cli/user_frame_inputs.hpp"
#include "cli/viewer/live_scene.hpp"
#include "cli/viewer/scene_json.hpp"
#include "cli/viewer/view_options.hpp"
#include "cli/viewer/viewer_server.hpp"
#include "engine/stream/frame_session.hpp"
#include "engine/weights/weight_set.hpp"
#include "runtime/context.hpp"

namespace longstream::cli {
namespace {

namespace fs = std::filesystem;

struct PendingFrame {
  std::string stem;
  double timestamp = 0;
  size_t source_index = 0;
  std::chrono::steady_clock::time_point captured_at;
  double capture_unix_s = 0;
  std::vector<uint8_t> rgb;
  UserFrameInputs user;
  std::optional<double> gap_before_s;
};

// --frame-files auto|yes|no: per-frame PNG / NPY / PLY files; auto = yes for files, no for
// live sources (an hours-long stream must not fill the disk).
bool want_frame_files(const ParsedArgs& args, bool live, const std::string& usage) {
  const std::string v = args.get("--frame-files", "auto");
  if (v == "auto") return !live;
  if (v == "yes") return true;
  if (v == "no") return false;
  throw UsageError("--frame-files must be auto, yes or no (got '" + v + "')", usage);
}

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
  for (int i = 0; i < argc; ++i)  // a whole dataset: cli/dataset/run_dataset_command.cpp
    if (std::string(argv[i]) == "--dataset" || std::string(argv[i]).rfind("--dataset=", 0) == 0)
      return run_dataset(argc, argv);
  ArgParser parser("longstream run",
                   "Reconstruct camera poses, depth and points from an image folder, a video, a camera or a\n"
                   "network stream, frame by frame. Defaults are the official release's (batch_refresh, causal,\n"
                   "stride 8, refresh 4). SIGINT/SIGTERM stop after the frame in flight and write every output\n"
                   "(exit 130/143); a second signal aborts at once. Exit codes: 0 done, 1 error, 2 usage,\n"
                   "3 a live source stalled (outputs written), 130/143 interrupted.");
  parser.option("--input", "DIR|VIDEO|CAMERA|URL",
                "image folder (png, else jpg, else jpeg; or scene/images/<camera>/), video file, camera\n"
                "      (/dev/videoN or an index) or stream (rtsp://, http(s)://, udp://, tcp://, ...)",
                true)
      .option("--output", "OUT_DIR", "output folder (refused if not empty, unless --overwrite)", true);
  add_model_options(parser);
  add_procedure_options(parser);
  add_session_options(parser);
  parser.option("--size", "N", "long side before the snap to multiples of 14", false, "518")
      .option("--stride", "N", "use every N-th frame", false, "1")
      .option("--max-frames", "N", "stop after N frames (0 = all)", false, "0")
      .option("--camera", "NAME", "camera folder of the images/<camera>/ layout (default: the first)")
      .flag("--no-drop", "live sources: process every frame (queued) instead of always the newest; files never drop")
      .option("--stall-timeout", "S", "live sources: stop when no frame came for S seconds (0 = wait forever)", false,
              "10")
      .option("--reconnect-after", "S", "live sources: a stream silent for S seconds has dropped: reopen it", false,
              "2")
      .flag("--no-reconnect", "live sources: end the run when the stream ends or breaks (no reopening)")
      .option("--gap-keyframe", "S", "live sources: after a reconnect gap longer than S seconds the next frame\n"
              "      is a keyframe", false, "1")
      .option("--results", "-|FILE", "write one JSON line per frame the moment it is done (- = standard output;\n"
              "      a FIFO is written into; an existing file is replaced only with --overwrite)")
      .option("--frame-files", "auto|yes|no",
              "per-frame PNG, NPY and PLY files (auto: yes for files, no for live sources)", false, "auto")
      .flag("--no-frame-points", "do not write per-frame PLY files")
      .flag("--no-videos", "do not write the MP4 previews (images/rgb.mp4, depth/dpt_plasma.mp4)")
      .flag("--save-inputs", "also write each preprocessed frame as inputs/frame_%06d.png")
      .flag("--overwrite", "replace the outputs in a non-empty output folder (and an existing --results file)")
      .flag("--quiet", "no progress line")
      .option("--view", "[PORT]", "serve the live viewer page while the run goes (default port " +
              std::to_string(viewer::kDefaultPort) + ", 0 = any free port;\n      the URL is printed)")
      .option("--view-host", "H", "address the --view page listens on (not loopback: a warning)", false, "127.0.0.1");
  add_point_filter_options(parser);
  add_known_camera_options(parser);
  add_colmap_options(parser, true);
  add_device_options(parser);
  parser.option("--dataset", "META_ROOT", "instead of --input: every sequence of a dataset (`longstream run --dataset X --help`)");
  // --view's port is optional (viewer::with_view_port).
  std::vector<std::string> arg_text = viewer::with_view_port(argc, argv);
  std::vector<char*> arg_ptrs;
  for (auto& a : arg_text) arg_ptrs.push_back(a.data());
  ParsedArgs args = parser.parse(int(arg_ptrs.size()), arg_ptrs.data());
  DeviceChoice choice = device_choice(args);
  const bool quiet = args.has("--quiet");
  if (args.has("--model") == args.has("--random-weights"))
    throw UsageError("give exactly one of --model FILE and --random-weights", parser.usage());
  const std::string input = args.get("--input");
  const std::string out_dir = args.get("--output");
  const bool live = is_live_input(input);
  const bool frame_files = want_frame_files(args, live, parser.usage());
  const double stall_timeout = args.get_double("--stall-timeout", 10);
  if (!(stall_timeout >= 0)) throw UsageError("--stall-timeout must be >= 0", parser.usage());
  const bool reconnect = live && !args.has("--no-reconnect");
  const double reconnect_after = args.get_double("--reconnect-after", 2);
  if (!(reconnect_after > 0)) throw UsageError("--reconnect-after must be > 0", parser.usage());
  const double gap_keyframe = args.get_double("--gap-keyframe", 1);
  if (!(gap_keyframe >= 0)) throw UsageError("--gap-keyframe must be >= 0", parser.usage());
  if (fs::exists(out_dir) && !fs::is_empty(out_dir) && !args.has("--overwrite"))
    throw std::runtime_error("output folder " + out_dir + " is not empty (use --overwrite to replace its outputs)");
  if (args.has("--results")) ResultsStream::check_target(args.get("--results"), args.has("--overwrite"));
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
  std::unique_ptr<FrameSource> source;
  if (live) {
    // Opened (and capturing, newest frame kept) before the model loads: an unreachable
    // source fails first, and the first frame processed is a current one.
    LiveSourceOptions lo;
    lo.size = so.size;
    lo.stride = so.stride;
    lo.max_frames = so.max_frames;
    lo.drop = !args.has("--no-drop");
    lo.stall_timeout_s = stall_timeout;
    lo.reconnect = reconnect;
    lo.reconnect_after_s = reconnect_after;
    source = open_live_source(input, lo);
  } else {
    source = prefetching(open_frame_source(input, so));
  }

  // The live viewer listens before the model loads: a port in use fails first, and a page
  // opened now shows the frames from the first one on.
  std::shared_ptr<viewer::LiveScene> view_scene;
  std::unique_ptr<viewer::ViewerServer> view_server;
  if (args.has("--view-host") && !args.has("--view")) throw UsageError("--view-host needs --view", parser.usage());
  if (args.has("--view")) {
    viewer::ServerOptions vo;
    try {
      vo = viewer::server_options("longstream run", args.get("--view-host", "127.0.0.1"), args.get("--view"));
    } catch (const std::invalid_argument& e) {
      throw UsageError(e.what(), parser.usage());
    }
    view_scene = std::make_shared<viewer::LiveScene>(viewer::folder_name(out_dir), filter);
    view_server = std::make_unique<viewer::ViewerServer>(view_scene, viewer::load_three_js(), vo);
    std::cerr << "longstream run: live viewer at " << view_server->url() << std::endl;
  }

  vk::Context ctx(device_options(choice));
  check_dtypes_supported(ctx.device(), choice);
  LoadedModel model = load_model(ctx, args, choice.weights_dtype, quiet);

  std::optional<Frame> first;
  try {
    first = source->next();
  } catch (const LiveSourceStalled& e) {
    std::cerr << "longstream run: " << e.what() << "; nothing was processed\n";
    return kExitStalled;
  }
  if (!first) throw std::runtime_error(input + ": no frames");
  const int64_t H = first->rgb.height, W = first->rgb.width;
  auto session = stream::make_session(ctx, *model.weights, H, W, o);
  const model::FrameGeometry& geo = session->geometry();
  source->take_newer(*first);  // live: the session's start took a while

  OutputOptions oo;
  oo.overwrite = args.has("--overwrite");
  oo.save_depth = oo.save_depth_previews = o.dense_outputs && frame_files;
  oo.save_images = frame_files;
  oo.save_frame_points = o.dense_outputs && frame_files && !args.has("--no-frame-points");
  oo.save_merged_points = o.dense_outputs;
  oo.save_videos = !args.has("--no-videos");
  oo.point_filter = filter;
  oo.colmap = colmap;
  oo.merged_selection = live ? MergedSelection::Reservoir : MergedSelection::Official;
  // From here on a signal stops the run cleanly: everything below is written.
  StopSignal stop;
  SequenceWriter writer;
  writer.open(out_dir, oo);
  if (args.has("--save-inputs")) fs::create_directories(fs::path(out_dir) / "inputs");
  FrameTimesFile frame_times;
  frame_times.open((fs::path(out_dir) / "poses" / "frame_times.txt").string());
  ResultsStream results;
  if (args.has("--results")) results.open(args.get("--results"), args.has("--overwrite"));

  Progress progress("longstream run", source->frame_count(), quiet);
  std::map<int64_t, PendingFrame> pending;
  LatencyStats latency;
  size_t done = 0;
  double gpu_ms = 0;
  on_reconnect_attempt(*source, [&](size_t attempt) { progress.reconnecting(attempt, done); });
  auto emit = [&](const std::vector<stream::StreamFrame>& frames) {
    for (const auto& f : frames) {
      auto it = pending.find(f.index);
      PendingFrame& meta = it->second;
      const double ms =
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - meta.captured_at).count();
      latency.add(ms);
      frame_times.add(f.index, meta.source_index, meta.timestamp, meta.capture_unix_s, ms);
      if (results.is_open()) {
        ResultLineFields line;
        line.frame = f.index;
        line.source_frame = meta.source_index;
        line.name = meta.stem;
        line.timestamp = meta.timestamp;
        line.capture_time = meta.capture_unix_s;
        line.latency_ms = ms;
        line.keyframe = f.is_keyframe;
        line.w2c = f.w2c;
        line.intrinsics = f.intrinsics;
        line.width = int(geo.width);
        line.height = int(geo.height);
        line.scale = f.scale;
        line.gap_before_s = meta.gap_before_s;
        results.write(result_line(line));
      }
      const pose::FrameResult result = to_result(f, std::move(meta), geo);
      if (view_scene) {
        const double s = progress.elapsed_s();
        const auto captured = source->capture_stats();
        view_scene->add_frame(result, {s > 0 ? double(done + 1) / s : 0.0, ms, captured ? captured->dropped : 0});
      }
      writer.add_frame(result);
      pending.erase(it);
      gpu_ms += f.gpu_ms;
      if (auto stats = source->capture_stats()) progress.set_dropped(stats->dropped);
      progress.update(++done);
    }
  };
  // Why the loop ended, for summary.json and the exit code.
  std::string stop_reason = "end of input";
  int exit_code = 0;
  std::optional<Frame> frame = std::move(first);
  while (frame) {
    // A file's frame was decoded ahead (prefetching, during the model load for the first
    // ones): its latency starts when the loop takes it. A live frame's starts at capture.
    if (!live) stamp_capture_time(*frame);
    if (args.has("--save-inputs")) {
      char name[32];
      std::snprintf(name, sizeof name, "frame_%06zu.png", frame->index);
      cv::Mat rgb(frame->rgb.height, frame->rgb.width, CV_8UC3, frame->rgb.pixels.data()), bgr;
      cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
      if (!cv::imwrite((fs::path(out_dir) / "inputs" / name).string(), bgr))
        throw std::runtime_error("cannot write " + (fs::path(out_dir) / "inputs" / name).string());
    }
    pending[int64_t(frame->index)] = {frame->name,        frame->timestamp,
                                      frame->source_index, frame->captured_at,
                                      frame->capture_unix_s, preprocess::rgb8_from_model_input(frame->chw, int(H), int(W)),
                                      user.for_frame(*frame, int(W), int(H)), frame->gap_before_s};
    // The scene may have moved while the source was silent (docs/streaming.md).
    if (frame->gap_before_s && *frame->gap_before_s > gap_keyframe) session->force_next_keyframe();
    emit(session->push(frame->chw));
    if (stop.requested()) break;
    try {
      frame = source->next();
    } catch (const LiveSourceStalled& e) {
      std::cerr << "longstream run: " << e.what() << "; writing the outputs of " << done << " frames\n";
      stop_reason = "stalled";
      exit_code = kExitStalled;
      break;
    } catch (const FrameSourceError& e) {
      if (!live) throw;
      std::cerr << "longstream run: " << e.what() << "; writing the outputs of " << done << " frames\n";
      stop_reason = std::string("source error: ") + e.what();
      exit_code = 1;
      break;
    }
  }
  // Read once: a signal that comes after this point no longer stops anything, so the
  // summary, the stop reason and the exit code must all say the same thing.
  const bool interrupted = stop.requested();
  if (interrupted) {
    stop_reason = "interrupted by " + stop.signal_name();
    exit_code = stop.exit_code();
  } else if (!frame && live) {
    const std::string why = end_reason(*source);
    if (!why.empty()) {
      std::cerr << "longstream run: " << input << ": " << why << " after " << session->frames_pushed()
                << " frames; writing the outputs\n";
      stop_reason = "source ended: " + why;
    } else if (so.max_frames && size_t(session->frames_pushed()) >= so.max_frames) {
      stop_reason = "max frames";
    }
  }
  emit(session->finish());
  progress.finish(done);
  results.close();
  frame_times.close();

  nlohmann::json summary;
  summary["device"] = ctx.device().caps().name;
  for (const auto& [key, value] : ctx.device().kernel_policy().fields()) summary["kernels"][key] = value;
  summary["model"] = model.description;
  summary["weights_dtype"] = graph::dtype_name(choice.weights_dtype);
  summary["kv_dtype"] = graph::dtype_name(choice.kv_dtype);
  summary["input"] = source->description();
  summary["live"] = live;
  summary["settings"] = {{"mode", mode_name(o.mode)},
                         {"attention", attention_name(o.attention)},
                         {"window", o.window},
                         {"keyframe_stride", o.keyframe_stride},
                         {"refresh", o.refresh},
                         {"size", so.size},
                         {"stride", so.stride},
                         {"max_frames", so.max_frames},
                         {"drop", live && !args.has("--no-drop")},
                         {"stall_timeout_s", stall_timeout},
                         {"reconnect", reconnect},
                         {"reconnect_after_s", reconnect_after},
                         {"gap_keyframe_s", gap_keyframe},
                         {"frame_files", frame_files},
                         {"model_input", {{"height", H}, {"width", W}}}};
  user.describe(summary, filter);
  const double wall = progress.elapsed_s();
  summary["frames"] = done;
  summary["interrupted"] = interrupted;
  summary["stop_reason"] = stop_reason;
  const auto stats = source->capture_stats();
  summary["frames_captured"] = stats ? stats->captured : done;
  summary["frames_dropped"] = stats ? stats->dropped : 0;
  if (reconnect) add_gap_summary(summary, source_gaps(*source));
  summary["latency_ms"] = latency.to_json();
  summary["timings"] = {{"wall_s", wall}, {"fps", wall > 0 ? double(done) / wall : 0.0}, {"gpu_ms_total", gpu_ms}};
  if (results.lines() || !results.ok())
    summary["results"] = {{"lines", results.lines()}, {"error", results.error()}};
  writer.finish(summary);
  if (view_scene) {
    view_scene->finish(summary);
    view_server->stop();  // the pages got the end event
  }
  if (!quiet) {
    std::cerr << "wrote " << done << " frames to " << out_dir;
    if (stats) std::cerr << " (" << stats->dropped << " dropped)";
    char text[96];
    std::snprintf(text, sizeof text, "; latency p50 %.0f ms, p95 %.0f ms, max %.0f ms", latency.percentile(50),
                  latency.percentile(95), latency.max());
    std::cerr << text << "\n";
  }
  return exit_code;
}

CommandRegistration registration("run", "reconstruct an image folder, a video, a camera or a stream", run_run);

}  // namespace
}  // namespace longstream::cli
