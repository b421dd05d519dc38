// longstream run: reconstructs an image folder, a video, a camera or a network stream,
// frame by frame, and writes the official outputs (poses, depth, points) plus TUM/KITTI
// trajectories and a summary; --results streams each frame's pose as a JSON line.
// SIGINT/SIGTERM stop cleanly after the frame in flight (cli/stop_signal.hpp).
// This file is the options; cli/run/run_loop.cpp is the run.
#include <filesystem>
#include <optional>
#include <string>

#include "cli/command_registry.hpp"
#include "cli/dataset/run_dataset_command.hpp"
#include "cli/export_options.hpp"
#include "cli/foxglove/foxglove_server.hpp"
#include "cli/model_loading.hpp"
#include "cli/run/resume_options.hpp"
#include "cli/run/run_loop.hpp"
#include "cli/user_frame_inputs.hpp"
#include "cli/viewer/view_options.hpp"
#include "engine/weights/weight_set.hpp"
#include "io/formats/results_stream.hpp"
#include "io/options/args.hpp"
#include "io/options/device_options.hpp"
#include "io/options/session_options.hpp"
#include "io/sources/live_source.hpp"

namespace longstream::cli {
namespace {

namespace fs = std::filesystem;

// --frame-files auto|yes|no: per-frame PNG / NPY / PLY files; auto = yes for files, no for
// live sources (an hours-long stream must not fill the disk).
bool want_frame_files(const io::ParsedArgs& args, bool live, const std::string& usage) {
  const std::string v = args.get("--frame-files", "auto");
  if (v == "auto") return !live;
  if (v == "yes") return true;
  if (v == "no") return false;
  throw io::UsageError("--frame-files must be auto, yes or no (got '" + v + "')", usage);
}

io::ArgParser run_parser() {
  io::ArgParser parser("longstream run",
                   "Reconstruct camera poses, depth and points from an image folder, a video, a camera or a\n"
                   "network stream, frame by frame. Defaults are the official release's (batch_refresh, causal,\n"
                   "stride 8, refresh 4). SIGINT/SIGTERM stop after the frame in flight and write every output\n"
                   "(exit 130/143); a second signal aborts at once. Exit codes: 0 done, 1 error, 2 usage,\n"
                   "3 a live source stalled (outputs written), 4 an output could not be written (a full disk:\n"
                   "the files written before it are whole), 130/143 interrupted.");
  parser.option("--input", "DIR|VIDEO|CAMERA|URL",
                "image folder (png, else jpg, else jpeg; or scene/images/<camera>/), video file, camera\n"
                "      (/dev/videoN or an index) or stream (rtsp://, http(s)://, udp://, tcp://, ...)",
                true)
      .option("--output", "OUT_DIR", "output folder (refused if not empty, unless --overwrite)", true);
  add_model_options(parser);
  io::add_procedure_options(parser);
  io::add_session_options(parser);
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
      .option("--checkpoint-every", "N", "write OUT/checkpoint.lsvk every N frames (0 = never; default: after each\n"
              "      keyframe refresh, at most every 30 s), so that --resume can continue the run", false, "refresh")
      .option("--resume", "OUT", "continue the run whose output folder is OUT from its checkpoint, with its options\n"
              "      (after a kill, a power cut, a stall or a full disk)")
      .flag("--quiet", "no progress line")
      .option("--view", "[PORT]", "serve the live viewer page while the run goes (default port " +
              std::to_string(viewer::kDefaultPort) + ", 0 = any free port;\n      the URL is printed)")
      .option("--view-host", "H", "address the --view page listens on (not loopback: a warning)", false, "127.0.0.1")
      .option("--foxglove", "[PORT]", "serve the run's ROS 2 messages live to Foxglove (WebSocket, default port " +
              std::to_string(foxglove::kDefaultPort) + ",\n      0 = any free port; the ws:// address is printed)")
      .option("--foxglove-host", "H", "address the --foxglove feed listens on (not loopback: a warning)", false,
              "127.0.0.1");
  add_point_filter_options(parser);
  add_known_camera_options(parser);
  add_colmap_options(parser, true);
  add_mcap_options(parser);
  io::add_device_options(parser);
  parser.option("--dataset", "META_ROOT", "instead of --input: every sequence of a dataset (`longstream run --dataset X --help`)");
  return parser;
}

// The settings the options give; the user's per-frame inputs (files read here) into `user`.
RunSettings run_settings(const io::ParsedArgs& args, const std::string& usage, std::optional<UserInputs>& user,
                         std::optional<RunCheckpoint> resume) {
  RunSettings s;
  s.resume = std::move(resume);
  s.device = io::device_choice(args);
  s.quiet = args.has("--quiet");
  if (args.has("--model") == args.has("--random-weights"))
    throw io::UsageError("give exactly one of --model FILE and --random-weights", usage);
  s.weights = weight_source(args);
  s.input = args.get("--input");
  s.out_dir = args.get("--output");
  s.overwrite = args.has("--overwrite");
  s.live = io::is_live_input(s.input);
  s.frame_files = want_frame_files(args, s.live, usage);
  s.stall_timeout_s = args.get_double("--stall-timeout", 10);
  if (!(s.stall_timeout_s >= 0)) throw io::UsageError("--stall-timeout must be >= 0", usage);
  s.reconnect = s.live && !args.has("--no-reconnect");
  s.reconnect_after_s = args.get_double("--reconnect-after", 2);
  if (!(s.reconnect_after_s > 0)) throw io::UsageError("--reconnect-after must be > 0", usage);
  s.gap_keyframe_s = args.get_double("--gap-keyframe", 1);
  if (!(s.gap_keyframe_s >= 0)) throw io::UsageError("--gap-keyframe must be >= 0", usage);
  if (!s.resume && fs::exists(s.out_dir) && !fs::is_empty(s.out_dir) && !s.overwrite)
    throw std::runtime_error("output folder " + s.out_dir + " is not empty (use --overwrite to replace its outputs)");
  if (args.has("--results")) {
    s.results = args.get("--results");
    io::ResultsStream::check_target(*s.results, s.overwrite || s.resume);
  }
  s.session = io::session_options(args);
  s.session.kv_dtype = s.device.kv_dtype;
  const io::PointFilter filter = point_filter(args);
  const auto colmap = colmap_options(args, s.overwrite, s.out_dir);
  const io::RosStamps stamps = s.live ? io::RosStamps::Capture : io::RosStamps::Source;
  const auto mcap = mcap_options(args, s.overwrite, s.resume.has_value(), stamps, filter, "--foxglove");
  if (colmap && !s.session.dense_outputs)
    throw io::UsageError("--colmap needs the depth head (drop --poses-only)", usage);
  user.emplace(args, s.quiet);

  // Cheap checks first: a bad model file or input fails before any device work.
  if (args.has("--model")) {
    auto file = weights::SafetensorsFile::open(args.get("--model"));
    weights::WeightSet::bind(file);
  }
  s.source.size = int(args.get_int("--size", 518));
  s.source.stride = size_t(args.get_int("--stride", 1));
  s.source.max_frames = size_t(args.get_int("--max-frames", 0));
  s.source.camera = args.get("--camera");
  s.drop = !args.has("--no-drop");
  s.save_inputs = args.has("--save-inputs");
  if (args.has("--view-host") && !args.has("--view")) throw io::UsageError("--view-host needs --view", usage);
  if (args.has("--view")) {
    try {
      s.view = viewer::server_options("longstream run", args.get("--view-host", "127.0.0.1"), args.get("--view"));
    } catch (const std::invalid_argument& e) {
      throw io::UsageError(e.what(), usage);
    }
  }
  if (args.has("--foxglove-host") && !args.has("--foxglove"))
    throw io::UsageError("--foxglove-host needs --foxglove", usage);
  if (args.has("--foxglove")) {
    s.foxglove_messages = ros_frame_options(args, stamps, filter);
    try {
      s.foxglove = viewer::server_options("longstream run", args.get("--foxglove-host", "127.0.0.1"),
                                          args.get("--foxglove"), "the Foxglove feed");
    } catch (const std::invalid_argument& e) {
      throw io::UsageError(e.what(), usage);
    }
  }

  const std::string every = args.get("--checkpoint-every", "refresh");
  if (every != "refresh") {
    s.checkpoint_every = args.get_int("--checkpoint-every", 0);
    if (s.checkpoint_every < 0) throw io::UsageError("--checkpoint-every must be >= 0 (0 = no checkpoints)", usage);
  }
  // A resumed run writes into its folder again: from its checkpoint on, or from the start
  // when it was killed before the first one.
  if (s.resume && s.resume->has_session && !s.live) s.source.skip = size_t(s.resume->record.frames_done);

  io::OutputOptions& oo = s.outputs;
  oo.overwrite = s.overwrite || s.resume;
  oo.save_depth = oo.save_depth_previews = s.session.dense_outputs && s.frame_files;
  oo.save_images = s.frame_files;
  oo.save_frame_points = s.session.dense_outputs && s.frame_files && !args.has("--no-frame-points");
  oo.save_merged_points = s.session.dense_outputs;
  oo.save_videos = !args.has("--no-videos");
  oo.point_filter = filter;
  oo.colmap = colmap;
  oo.mcap = mcap;
  oo.merged_selection = s.live ? io::MergedSelection::Reservoir : io::MergedSelection::Official;
  return s;
}

int run_run(int argc, char** argv) {
  for (int i = 0; i < argc; ++i)  // a whole dataset: cli/dataset/run_dataset_command.cpp
    if (std::string(argv[i]) == "--dataset" || std::string(argv[i]).rfind("--dataset=", 0) == 0)
      return run_dataset(argc, argv);
  io::ArgParser parser = run_parser();
  // --view's and --foxglove's ports are optional (viewer::with_default_port).
  std::vector<std::string> arg_text =
      viewer::with_default_port(viewer::with_view_port(argc, argv), "--foxglove", foxglove::kDefaultPort);
  std::optional<RunCheckpoint> resume;
  const std::optional<std::string> resume_folder = take_resume_folder(arg_text, parser.usage());
  if (resume_folder) {
    resume = read_run_checkpoint(*resume_folder);
    arg_text = resumed_arguments(parser, resume->record.args, arg_text);
  }
  std::vector<char*> arg_ptrs;
  for (auto& a : arg_text) arg_ptrs.push_back(a.data());
  io::ParsedArgs args = parser.parse(int(arg_ptrs.size()), arg_ptrs.data());
  std::optional<UserInputs> user;
  RunSettings settings = run_settings(args, parser.usage(), user, std::move(resume));
  settings.args = std::move(arg_text);
  std::error_code ec;
  if (resume_folder && !fs::equivalent(*resume_folder, settings.out_dir, ec))
    throw io::UsageError("--resume " + *resume_folder + ": the run's output folder is " + settings.out_dir +
                             " (resume it there, or move it back)",
                         parser.usage());
  return run_sequence(std::move(settings), *user);
}

CommandRegistration registration("run", "reconstruct an image folder, a video, a camera or a stream", run_run);

}  // namespace
}  // namespace longstream::cli
