#include "io/writers/mcap_recording.hpp"

#include <filesystem>
#include <stdexcept>

#include "io/formats/python_float.hpp"

namespace longstream::io {

namespace fs = std::filesystem;

std::string McapRecordingOptions::fingerprint() const {
  const RosFrameOptions& r = ros;
  return file + ' ' + mcap_compression_name(mcap.compression) + ' ' + std::to_string(mcap.chunk_size) + ' ' +
         r.world_frame + ' ' + r.camera_frame + ' ' + std::to_string(int(r.stamps)) + ' ' + python_float_repr(r.fps) +
         ' ' + std::to_string(r.max_points) + ' ' + python_float_repr(r.path_interval_s) + ' ' +
         std::to_string(r.jpeg_quality);
}

void McapRecording::check_target(const McapRecordingOptions& o) {
  const fs::path file(o.file);
  std::error_code ec;
  if (o.file.empty()) throw std::runtime_error("--mcap needs a file name");
  if (fs::is_directory(file, ec)) throw std::runtime_error("--mcap " + o.file + " is a folder");
  const fs::path parent = file.parent_path().empty() ? fs::path(".") : file.parent_path();
  if (!fs::is_directory(parent, ec)) throw std::runtime_error("--mcap " + o.file + ": no folder " + parent.string());
  if (fs::exists(file, ec) && !o.overwrite)
    throw std::runtime_error("--mcap " + o.file + " exists (use --overwrite to replace it)");
}

McapRecording::McapRecording(McapRecordingOptions options)
    : options_(std::move(options)),
      ros_(options_.ros),
      mcap_(std::make_unique<McapWriter>(options_.file, ros_.topics(), options_.mcap)) {}

McapRecording::McapRecording(McapRecordingOptions options, std::istream& state)
    : options_(std::move(options)), ros_(options_.ros) {
  ros_.restore(state);
  mcap_ = std::make_unique<McapWriter>(options_.file, ros_.topics(), options_.mcap, state);
}

void McapRecording::add_frame(const FrameResult& frame) {
  for (const RosMessage& m : ros_.messages(frame)) mcap_->write(m);
}

void McapRecording::save(std::ostream& state) {
  ros_.save(state);
  mcap_->save(state);
}

nlohmann::json McapRecording::finish() {
  for (const RosMessage& m : ros_.closing_messages()) mcap_->write(m);
  mcap_->finish();
  return {{"file", options_.file},
          {"messages", mcap_->message_count()},
          {"chunks", mcap_->chunk_count()},
          {"compression", mcap_compression_name(options_.mcap.compression)}};
}

}  // namespace longstream::io
