#include "cli/export_options.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include "engine/preprocess/intrinsics_mapping.hpp"

namespace longstream::cli {

void add_known_camera_options(io::ArgParser& parser) {
  parser
      .option("--intrinsics", "FX,FY,CX,CY",
              "known intrinsics in original-image pixels (OpenCV convention); used instead of the predicted ones "
              "for depth unprojection and exports (the network does not take them)")
      .option("--calibration", "FILE",
              "known intrinsics from an OpenCV YAML/JSON camera matrix, a KITTI calib.txt (P2) or a COLMAP "
              "cameras.txt with one camera");
}

void add_point_filter_options(io::ArgParser& parser) {
  parser.option("--min-confidence", "C", "point outputs: drop points below this confidence", false, "0")
      .option("--confidence-percentile", "P",
              "point outputs: per frame, drop the P % least confident of the points the masks leave", false, "0")
      .option("--masks", "DIR", "one mask per frame (0 = drop the pixel; <stem>.png or <parent>__<stem>.png)");
}

void add_colmap_options(io::ArgParser& parser, bool with_dir) {
  if (with_dir) parser.option("--colmap", "DIR", "also write a COLMAP model (DIR/images, DIR/sparse/0)");
  parser.flag("--colmap-text", "COLMAP model as .txt instead of .bin")
      .flag("--shared-camera", "COLMAP: one camera for all images (the mean intrinsics) instead of one per image")
      .option("--colmap-max-points", "N", "COLMAP: at most N points3D (the merged cloud's selection)", false,
              "2000000");
}

void add_mcap_options(io::ArgParser& parser) {
  parser.option("--mcap", "FILE", "also record the frames as ROS 2 messages in an MCAP file (docs/robotics.md)")
      .option("--mcap-compression", "none|lz4|zstd", "MCAP chunk compression", false, "zstd")
      .option("--mcap-max-points", "N", "MCAP: at most N points per /points message (0 = no /points)", false, "50000")
      .option("--mcap-chunk-size", "BYTES", "MCAP: uncompressed bytes a chunk collects before it is written", false,
              "1048576")
      .option("--frame-id-world", "ID", "ROS messages: the world frame's id (the first camera's frame)", false, "world")
      .option("--frame-id-camera", "ID",
              "ROS messages: the camera's frame id (an optical frame: x right, y down, z forward)", false, "camera")
      .option("--fps", "F", "ROS messages: image folders' frame rate; stamps are the image's position / F", false,
              "30");
}

io::RosFrameOptions ros_frame_options(const io::ParsedArgs& args, io::RosStamps stamps, const io::PointFilter& filter) {
  io::RosFrameOptions r;
  r.world_frame = args.get("--frame-id-world", "world");
  r.camera_frame = args.get("--frame-id-camera", "camera");
  if (r.world_frame.empty() || r.camera_frame.empty() || r.world_frame == r.camera_frame)
    throw io::UsageError("--frame-id-world and --frame-id-camera must be two different, non-empty ids", args.usage());
  r.fps = args.get_double("--fps", 30);
  if (!(r.fps > 0) || !std::isfinite(r.fps)) throw io::UsageError("--fps must be > 0", args.usage());
  r.stamps = stamps;
  r.point_filter = filter;
  return r;
}

std::optional<io::McapRecordingOptions> mcap_options(const io::ParsedArgs& args, bool overwrite, bool resumed,
                                                     io::RosStamps stamps, const io::PointFilter& filter,
                                                     const char* also) {
  if (!args.has("--mcap")) {
    for (const char* o : {"--mcap-compression", "--mcap-max-points", "--mcap-chunk-size"})
      if (args.has(o)) throw io::UsageError(std::string(o) + " needs --mcap FILE", args.usage());
    if (!(also && args.has(also)))
      for (const char* o : {"--frame-id-world", "--frame-id-camera", "--fps"})
        if (args.has(o))
          throw io::UsageError(std::string(o) + " needs --mcap FILE" + (also ? std::string(" or ") + also : ""),
                               args.usage());
    return std::nullopt;
  }
  io::McapRecordingOptions o;
  o.file = args.get("--mcap");
  o.overwrite = overwrite;
  const std::string c = args.get("--mcap-compression", "zstd");
  if (c == "none") o.mcap.compression = io::McapCompression::None;
  else if (c == "lz4") o.mcap.compression = io::McapCompression::Lz4;
  else if (c == "zstd") o.mcap.compression = io::McapCompression::Zstd;
  else throw io::UsageError("--mcap-compression must be none, lz4 or zstd (got '" + c + "')", args.usage());
  const long long points = args.get_int("--mcap-max-points", 50000);
  if (points < 0) throw io::UsageError("--mcap-max-points must be >= 0", args.usage());
  const long long chunk = args.get_int("--mcap-chunk-size", 1 << 20);
  if (chunk < 1) throw io::UsageError("--mcap-chunk-size must be >= 1", args.usage());
  o.mcap.chunk_size = size_t(chunk);
  o.ros = ros_frame_options(args, stamps, filter);
  o.ros.max_points = size_t(points);
  o.chunk_per_frame = stamps == io::RosStamps::Capture;  // live: a chunk a frame
  if (!resumed) io::McapRecording::check_target(o);
  return o;
}

io::PointFilter point_filter(const io::ParsedArgs& args) {
  io::PointFilter f;
  const double c = args.get_double("--min-confidence", 0), p = args.get_double("--confidence-percentile", 0);
  if (!std::isfinite(c) || c < 0) throw io::UsageError("--min-confidence must be a number >= 0", args.usage());
  if (!(p >= 0 && p <= 100)) throw io::UsageError("--confidence-percentile must be in 0..100", args.usage());
  f.min_confidence = float(c);
  f.percentile = p;
  return f;
}

nlohmann::json point_filter_json(const io::PointFilter& f, const std::string& masks_dir) {
  nlohmann::json j = {{"min_confidence", f.min_confidence}, {"confidence_percentile", f.percentile}};
  j["masks"] = masks_dir.empty() ? nlohmann::json(nullptr) : nlohmann::json(masks_dir);
  return j;
}

std::optional<io::ColmapExportOptions> colmap_options(const io::ParsedArgs& args, bool overwrite, const std::string& output_dir) {
  if (!args.has("--colmap")) {
    for (const char* o : {"--colmap-text", "--shared-camera", "--colmap-max-points"})
      if (args.has(o)) throw io::UsageError(std::string(o) + " needs --colmap DIR", args.usage());
    return std::nullopt;
  }
  io::ColmapExportOptions o;
  o.dir = args.get("--colmap");
  if (o.dir.empty()) throw io::UsageError("--colmap needs a folder", args.usage());
  if (std::filesystem::weakly_canonical(o.dir) == std::filesystem::weakly_canonical(output_dir))
    throw io::UsageError("--colmap needs a folder of its own, not the run's output folder", args.usage());
  o.text = args.has("--colmap-text");
  o.shared_camera = args.has("--shared-camera");
  const long long n = args.get_int("--colmap-max-points", 2000000);
  if (n < 1) throw io::UsageError("--colmap-max-points must be >= 1", args.usage());
  o.max_points = size_t(n);
  o.overwrite = overwrite;
  io::ColmapExport::check_folder(o);  // refuse before any device work
  return o;
}

std::optional<KnownCamera> KnownCamera::from_args(const io::ParsedArgs& args, bool quiet) {
  const bool list = args.has("--intrinsics"), file = args.has("--calibration");
  if (list && file) throw io::UsageError("give --intrinsics or --calibration, not both", args.usage());
  if (!list && !file) return std::nullopt;
  if (list) return KnownCamera(pose::parse_intrinsics_list(args.get("--intrinsics")), "--intrinsics");
  const std::string path = args.get("--calibration");
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw std::runtime_error("--calibration " + path + ": no such file");
  if (std::filesystem::file_size(path, ec) > (1u << 20))
    throw std::runtime_error("--calibration " + path + ": larger than 1 MiB, not a calibration file");
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  if (!in) throw std::runtime_error("--calibration " + path + ": cannot read");
  pose::Calibration c;
  try {
    c = pose::parse_calibration(ss.str());
  } catch (const pose::CalibrationError& e) {
    throw std::runtime_error("--calibration " + path + ": " + e.what());
  }
  if (c.distorted && !quiet)
    std::cerr << "warning: " << path
              << " has non-zero distortion coefficients; they are ignored (the images are not undistorted)\n";
  return KnownCamera(c, path);
}

KnownCamera::KnownCamera(pose::Calibration calibration, std::string source)
    : calibration_(std::move(calibration)), source_(std::move(source)) {}

pose::Intrinsics KnownCamera::model_intrinsics(int sw, int sh, int mw, int mh) {
  const auto key = std::make_pair(sw, sh);
  if (auto it = mapped_.find(key); it != mapped_.end()) return it->second;
  if (sw <= 0 || sh <= 0)
    throw std::runtime_error(source_ + ": the original image size is unknown, so the intrinsics cannot be mapped");
  if (calibration_.width > 0 && (calibration_.width != sw || calibration_.height != sh))
    throw std::runtime_error(source_ + " is for " + std::to_string(calibration_.width) + "x" +
                             std::to_string(calibration_.height) + " images, but the images are " + std::to_string(sw) +
                             "x" + std::to_string(sh));
  if (const std::string why = preprocess::invalid_intrinsics(calibration_.K, sw, sh); !why.empty())
    throw std::runtime_error(source_ + ": impossible intrinsics for the " + std::to_string(sw) + "x" +
                             std::to_string(sh) + " images: " + why);
  const auto k = preprocess::intrinsics_to_model_pixels(calibration_.K, sw, sh, mw, mh);
  mapped_[key] = k;
  return k;
}

nlohmann::json KnownCamera::describe() const {
  const auto& k = calibration_.K;
  nlohmann::json j = {{"source", source_},
                      {"format", calibration_.format},
                      {"original", {{"fx", k.fx}, {"fy", k.fy}, {"cx", k.cx}, {"cy", k.cy}}},
                      {"distortion_ignored", calibration_.distorted}};
  if (mapped_.size() == 1) {
    const auto& m = mapped_.begin()->second;
    j["model"] = {{"fx", m.fx}, {"fy", m.fy}, {"cx", m.cx}, {"cy", m.cy}};
  }
  return j;
}

}  // namespace longstream::cli
