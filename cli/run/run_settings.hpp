#pragma once
// Everything `longstream run` was told, checked and parsed (cli/commands/run.cpp) before any
// device work; the run loop (run_loop.hpp) reads only this.
#include <optional>
#include <string>
#include <vector>

#include "cli/run/run_checkpoint.hpp"
#include "cli/viewer/viewer_server.hpp"
#include "engine/model/weight_source.hpp"
#include "engine/stream/frame_session.hpp"
#include "io/options/device_options.hpp"
#include "io/sources/frame_source.hpp"
#include "io/writers/ros_frame_messages.hpp"
#include "io/writers/sequence_writer.hpp"

namespace longstream::cli {

struct RunSettings {
  std::string input;    // folder, video, camera or URL
  std::string out_dir;
  bool live = false;    // a camera or a network stream (io::is_live_input)
  bool quiet = false;
  bool overwrite = false;
  bool frame_files = true;   // --frame-files, resolved
  bool save_inputs = false;  // inputs/frame_%06d.png
  bool drop = true;          // live sources: always the newest frame (--no-drop: every frame)
  double stall_timeout_s = 10;
  bool reconnect = false;        // live sources: reopen a stream that dropped (--no-reconnect: off)
  double reconnect_after_s = 2;  // a live source silent this long has dropped
  double gap_keyframe_s = 1;     // after a longer gap the next frame is a keyframe
  io::FrameSourceOptions source;
  io::DeviceChoice device;
  model::WeightSource weights;
  stream::SessionOptions session;
  io::OutputOptions outputs;                    // what the run folder gets
  std::optional<std::string> results;           // --results target
  std::optional<viewer::ServerOptions> view;    // --view
  std::optional<viewer::ServerOptions> foxglove;  // --foxglove
  io::RosFrameOptions foxglove_messages;          // its messages' frame ids, stamps, points filter
  // Checkpoints (run_checkpoint.hpp): every N frames; -1 the default cadence; 0 none.
  int64_t checkpoint_every = -1;
  std::vector<std::string> args;   // the options as given, for the checkpoint's record
  std::optional<RunCheckpoint> resume;  // --resume: the checkpoint the run continues
};

}  // namespace longstream::cli
