#pragma once
// The options `run` and `export` share for what leaves the engine: known intrinsics,
// masks and confidence filters, and the COLMAP export. Declared only here, so both
// commands take the same names, defaults and checks.
#include <map>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "io/options/args.hpp"
#include "io/writers/colmap_export.hpp"
#include "io/writers/mcap_recording.hpp"
#include "io/formats/point_selection.hpp"
#include "engine/pose/calibration_file.hpp"

namespace longstream::cli {

// --intrinsics fx,fy,cx,cy and --calibration FILE (original-image pixels).
void add_known_camera_options(io::ArgParser& parser);
// --min-confidence C, --confidence-percentile P, --masks DIR.
void add_point_filter_options(io::ArgParser& parser);
// --colmap DIR (only when `with_dir`: export has it required, positional-like),
// --colmap-text, --shared-camera, --colmap-max-points N.
void add_colmap_options(io::ArgParser& parser, bool with_dir);

// --mcap FILE and how it is recorded: --mcap-compression, --mcap-max-points,
// --mcap-chunk-size, --frame-id-world, --frame-id-camera, --fps (docs/robotics.md).
void add_mcap_options(io::ArgParser& parser);
// The recording's options, or nullopt without --mcap (the others then are a usage error,
// but for the frame ids and --fps when the option `also` is given: run's --foxglove uses
// them too); FILE checked before any work (io::McapRecording::check_target unless `resumed`).
// `stamps`: capture times (live sources) or the source's; `filter`: the run's points filter.
std::optional<io::McapRecordingOptions> mcap_options(const io::ParsedArgs& args, bool overwrite, bool resumed,
                                                     io::RosStamps stamps, const io::PointFilter& filter,
                                                     const char* also = nullptr);
// The ROS messages' frame ids (--frame-id-world, --frame-id-camera), --fps, stamps and point
// filter, for the recording and the live feed alike (max_points: the default).
io::RosFrameOptions ros_frame_options(const io::ParsedArgs& args, io::RosStamps stamps, const io::PointFilter& filter);

// The filter of --min-confidence / --confidence-percentile; io::UsageError when out of range.
io::PointFilter point_filter(const io::ParsedArgs& args);
nlohmann::json point_filter_json(const io::PointFilter& filter, const std::string& masks_dir);

// The COLMAP options, or nullopt without --colmap, checked before any work: the folder
// is not `output_dir` (the run's) and is empty or an earlier export (io::ColmapExport).
std::optional<io::ColmapExportOptions> colmap_options(const io::ParsedArgs& args, bool overwrite, const std::string& output_dir);

// Given intrinsics mapped to model pixels, per original image size. Checks once per
// size: a size the calibration file declares must equal the image's, and the values must
// be plausible for it (preprocess::invalid_intrinsics); errors are one line.
class KnownCamera {
 public:
  // nullopt without --intrinsics / --calibration; both together is a UsageError. Reads
  // and parses the file (at most 1 MiB); prints a warning when it has distortion.
  static std::optional<KnownCamera> from_args(const io::ParsedArgs& args, bool quiet);
  explicit KnownCamera(pose::Calibration calibration, std::string source);

  pose::Intrinsics model_intrinsics(int source_width, int source_height, int model_width, int model_height);
  // {"source", "format", "original": {fx, fy, cx, cy}, "distortion_ignored"}.
  nlohmann::json describe() const;

 private:
  pose::Calibration calibration_;
  std::string source_;
  std::map<std::pair<int, int>, pose::Intrinsics> mapped_;
};

}  // namespace longstream::cli
