#pragma once
// `run --mcap FILE` / `export OUT --mcap FILE`: each frame's ROS 2 messages
// (ros_frame_messages.hpp) into an MCAP file (io/formats/mcap_writer.hpp) as the frames
// come; docs/robotics.md. FILE is written as its partial name until finish(), so after a
// kill it is readable up to its last complete chunk; save() / the state constructor
// continue it after a kill from a checkpoint (docs/outputs.md, "Resuming a run").
#include <istream>
#include <memory>
#include <ostream>
#include <string>

#include <nlohmann/json.hpp>

#include "io/formats/frame_result.hpp"
#include "io/formats/mcap_writer.hpp"
#include "io/writers/ros_frame_messages.hpp"

namespace longstream::io {

struct McapRecordingOptions {
  std::string file;
  bool overwrite = false;  // replace an existing FILE
  McapWriterOptions mcap;
  RosFrameOptions ros;
  // What must match for a resumed run to continue the file.
  std::string fingerprint() const;
};

class McapRecording {
 public:
  // Refuses (std::runtime_error, one line) FILE that is a folder, is in a missing folder,
  // or exists without `overwrite`: checked before any work.
  static void check_target(const McapRecordingOptions& options);

  explicit McapRecording(McapRecordingOptions options);
  McapRecording(McapRecordingOptions options, std::istream& state);

  void add_frame(const FrameResult& frame);
  void save(std::ostream& state);
  // The last /trajectory, the summary, the rename; {"file", "messages", "chunks", "compression"}.
  nlohmann::json finish();

  // The file being written (kept by a resume's clean-up of partial files).
  std::string partial_path() const { return McapWriter::partial_path(options_.file); }

 private:
  McapRecordingOptions options_;
  RosFrameMessages ros_;
  std::unique_ptr<McapWriter> mcap_;
};

}  // namespace longstream::io
