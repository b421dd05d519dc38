#include "cli/run/run_loop.hpp"

#include <filesystem>
#include <iostream>

#include "cli/foxglove/live_feed.hpp"
#include "cli/model_loading.hpp"
#include "cli/run/gap_summary.hpp"
#include "cli/run/crash_point.hpp"
#include "cli/run/finished_frame.hpp"
#include "cli/run/run_outputs.hpp"
#include "cli/run/run_summary.hpp"
#include "cli/stop_signal.hpp"
#include "cli/viewer/scene_json.hpp"
#include "cli/viewer/three_js.hpp"
#include "engine/preprocess/model_input_rgb8.hpp"
#include "engine/stream/session_checkpoint.hpp"
#include "engine/stream/tagged_session.hpp"
#include "io/sources/live_source.hpp"
#include "io/writers/image_files.hpp"
#include "runtime/context.hpp"

namespace longstream::cli {
namespace {

namespace fs = std::filesystem;
using Session = stream::TaggedSession<FrameTag>;

std::unique_ptr<io::FrameSource> open_source(const RunSettings& s) {
  if (!s.live) return io::prefetching(io::open_frame_source(s.input, s.source));
  // Opened (and capturing, newest frame kept) before the model loads: an unreachable
  // source fails first, and the first frame processed is a current one.
  io::LiveSourceOptions lo;
  lo.size = s.source.size;
  lo.stride = s.source.stride;
  // A resumed live run hands out what is left of --max-frames.
  const size_t done = s.resume && s.resume->has_session ? size_t(s.resume->record.frames_done) : 0;
  lo.max_frames = s.source.max_frames ? s.source.max_frames - std::min(done, s.source.max_frames) : 0;
  lo.drop = s.drop;
  lo.stall_timeout_s = s.stall_timeout_s;
  lo.stop_requested = stop_requested;
  lo.reconnect = s.reconnect;
  lo.reconnect_after_s = s.reconnect_after_s;
  return io::open_live_source(s.input, lo);
}

void save_input(const RunSettings& s, const io::Frame& frame) {
  char name[32];
  std::snprintf(name, sizeof name, "frame_%06zu.png", frame.index);
  io::write_rgb_png((fs::path(s.out_dir) / "inputs" / name).string(), frame.rgb.pixels, frame.rgb.height,
                    frame.rgb.width);
}

// What the loop knows of a frame when it pushes it.
FrameTag tag_for(io::Frame& frame, UserInputs& user, int height, int width) {
  FrameTag tag;
  io::FrameResult& r = tag.result;
  r.stem = frame.name;
  r.timestamp = frame.timestamp;
  r.source_index = frame.source_index;
  r.capture_unix_s = frame.capture_unix_s;
  r.gap_before_s = frame.gap_before_s;
  r.height = height;
  r.width = width;
  r.rgb = preprocess::rgb8_from_model_input(frame.chw, height, width);
  user.for_frame(frame, width, height).apply_to(r);
  tag.captured_at = frame.captured_at;
  return tag;
}

double ms_since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t).count();
}

}  // namespace

int run_sequence(RunSettings s, UserInputs& user) {
  const auto started = std::chrono::steady_clock::now();
  std::unique_ptr<io::FrameSource> source = open_source(s);

  // The live viewer listens before the model loads: a port in use fails first, and a page
  // opened now shows the frames from the first one on.
  std::shared_ptr<viewer::LiveScene> view_scene;
  std::unique_ptr<viewer::ViewerServer> view_server;
  if (s.view) {
    view_scene = std::make_shared<viewer::LiveScene>(viewer::folder_name(s.out_dir), s.outputs.point_filter);
    view_server = std::make_unique<viewer::ViewerServer>(view_scene, viewer::load_three_js(), *s.view);
    std::cerr << "longstream run: live viewer at " << view_server->url() << std::endl;
  }
  // The Foxglove feed likewise (docs/robotics.md, "The live Foxglove feed").
  std::unique_ptr<foxglove::LiveFeed> feed;
  if (s.foxglove) {
    feed = std::make_unique<foxglove::LiveFeed>(*s.foxglove, s.foxglove_messages);
    std::cerr << "longstream run: Foxglove feed at " << feed->url() << std::endl;
  }

  vk::Context ctx(io::device_options(s.device));
  io::check_dtypes_supported(ctx.device(), s.device);
  LoadedModel model = load_model(ctx, s.weights, s.device.weights_dtype, s.quiet);

  // A resumed run continues its checkpoint's session; it may have no frame left to do.
  const RunCheckpoint* resumed = s.resume && s.resume->has_session ? &*s.resume : nullptr;
  std::optional<io::Frame> frame;
  try {
    frame = source->next();
  } catch (const io::LiveSourceStalled& e) {
    std::cerr << "longstream run: " << e.what() << "; nothing was processed\n";
    return kExitStalled;
  }
  if (!frame && !resumed) throw std::runtime_error(s.input + ": no frames");
  const int H = resumed ? int(resumed->record.height) : frame->rgb.height;
  const int W = resumed ? int(resumed->record.width) : frame->rgb.width;
  if (resumed && frame && (frame->rgb.height != H || frame->rgb.width != W))
    throw std::runtime_error(s.input + ": frame " + std::to_string(frame->index) + " is " +
                             std::to_string(frame->rgb.height) + "x" + std::to_string(frame->rgb.width) +
                             " after preprocessing, the checkpoint's frames are " + std::to_string(H) + "x" +
                             std::to_string(W));
  Session session(resumed ? stream::restore_session(ctx, *model.weights, resumed->file,
                                                    stream::CheckpointIdentity{s.session, H, W})
                          : stream::make_session(ctx, *model.weights, H, W, s.session));
  if (frame) source->take_newer(*frame);  // live: the session's start took a while
  // A live source counts from 0 again after a resume; the run's frame numbers go on.
  const size_t index_offset = resumed && s.live ? size_t(resumed->record.frames_done) : 0;

  // From here on a signal stops the run cleanly: everything below is written.
  StopSignal stop;
  RunOutputs outputs(s, view_scene, feed.get(), source->frame_count(), started, resumed ? &resumed->outputs : nullptr);
  io::on_reconnect_attempt(*source, [&](size_t attempt) { outputs.reconnecting(attempt); });
  if (resumed) {  // restored: the checkpoint's bytes (up to GBs at the released size) can go
    s.resume->file = {};
    std::string().swap(s.resume->outputs);
  }
  RunRecord record{s.args, session.session().frames_pushed(), H, W, s.resume ? s.resume->record.resumes + 1 : 0};
  CheckpointSchedule checkpoints(s.checkpoint_every, s.session);
  // Live: the gaps of the runs before a resume, and the one the kill left.
  std::vector<io::SourceGap> earlier_gaps = resumed ? resumed->record.gaps : std::vector<io::SourceGap>{};
  if (resumed && s.live) {
    const double gap = io::unix_now() - resumed->record.written_unix_s;
    earlier_gaps.push_back({resumed->record.written_unix_s, gap, "the run stopped (resumed from its checkpoint)", 0, true});
    if (frame) frame->gap_before_s = gap;
  }
  auto all_gaps = [&] {
    std::vector<io::SourceGap> gaps = earlier_gaps;
    for (auto& g : io::source_gaps(*source)) gaps.push_back(std::move(g));
    return gaps;
  };
  if (s.checkpoint_every != 0 && !resumed) write_run_record(s.out_dir, record);
  auto emit = [&](std::vector<Session::Finished>&& finished) {
    for (auto& f : finished) {
      const double ms = ms_since(f.tag.captured_at);
      const double gpu_ms = f.frame.gpu_ms;
      const auto stats = source->capture_stats();
      outputs.add(finished_result(std::move(f.frame), std::move(f.tag)), ms, gpu_ms,
                  stats ? std::optional<size_t>(stats->dropped) : std::nullopt);
    }
    record.frames_done = session.session().frames_pushed();
    if (session.pending() == 0 && checkpoints.due(record.frames_done)) {
      record.gaps = all_gaps();
      record.written_unix_s = io::unix_now();
      write_run_checkpoint(s.out_dir, record, session.session(), outputs.save());
      checkpoints.written(record.frames_done);
    }
  };
  const CrashPoint crash;  // testing: a kill -9 at a chosen frame
  RunEnd end;
  while (frame) {
    frame->index += index_offset;
    // A file's frame was decoded ahead (prefetching, during the model load for the first
    // ones): its latency starts when the loop takes it. A live frame's starts at capture.
    if (!s.live) io::stamp_capture_time(*frame);
    if (s.save_inputs) save_input(s, *frame);
    FrameTag tag = tag_for(*frame, user, H, W);
    // The scene may have moved while the source was silent (docs/streaming.md).
    if (frame->gap_before_s && *frame->gap_before_s > s.gap_keyframe_s) session.session().force_next_keyframe();
    auto finished = session.push(frame->chw, std::move(tag));
    crash.at(frame->index);
    emit(std::move(finished));
    if (stop.requested()) break;
    try {
      frame = source->next();
    } catch (const io::LiveSourceStalled& e) {
      std::cerr << "longstream run: " << e.what() << "; writing the outputs of " << outputs.frames() << " frames\n";
      end = {"stalled", kExitStalled};
      break;
    } catch (const io::FrameSourceError& e) {
      if (!s.live) throw;
      std::cerr << "longstream run: " << e.what() << "; writing the outputs of " << outputs.frames() << " frames\n";
      end = {std::string("source error: ") + e.what(), 1};
      break;
    }
  }
  // Read once: a signal that comes after this point no longer stops anything, so the
  // summary, the stop reason and the exit code must all say the same thing.
  const bool interrupted = stop.requested();
  if (interrupted) {
    end = {"interrupted by " + stop.signal_name(), stop.exit_code()};
  } else if (!frame && s.live) {
    const std::string why = io::end_reason(*source);
    const int64_t pushed = session.session().frames_pushed();
    if (!why.empty()) {
      std::cerr << "longstream run: " << s.input << ": " << why << " after " << pushed
                << " frames; writing the outputs\n";
      end.stop_reason = "source ended: " + why;
    } else if (s.source.max_frames && size_t(pushed) >= s.source.max_frames) {
      end.stop_reason = "max frames";
    }
  }
  emit(session.finish());
  outputs.close_streams();

  nlohmann::json summary = run_summary(s, ctx.device(), model.description, *source, H, W);
  summary["interrupted"] = interrupted;
  summary["stop_reason"] = end.stop_reason;
  const auto stats = source->capture_stats();
  summary["frames_captured"] = stats ? stats->captured : outputs.frames();
  summary["frames_dropped"] = stats ? stats->dropped : 0;
  if (s.reconnect) add_gap_summary(summary, all_gaps());
  if (record.resumes) summary["resumes"] = record.resumes;
  user.describe(summary, s.outputs.point_filter);
  outputs.finish(summary);
  // A file run that reached the end of its input has nothing left to resume.
  if (!s.live && !interrupted && end.exit_code == 0) std::filesystem::remove(checkpoint_path(s.out_dir));
  if (view_server) view_server->stop();  // the pages got the end event
  if (!s.quiet) print_final_line(s.out_dir, outputs, stats);
  if (feed && !s.quiet) std::cerr << feed->final_line() << "\n";
  return end.exit_code;
}

}  // namespace longstream::cli
