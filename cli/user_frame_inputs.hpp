#pragma once
// What the user gives `run` per frame besides the images: known intrinsics (--intrinsics,
// --calibration) and masks (--masks), resolved for each frame at model resolution.
#include <cstdint>
#include <optional>
#include <vector>

#include <nlohmann/json.hpp>

#include "io/options/args.hpp"
#include "cli/export_options.hpp"
#include "io/sources/frame_masks.hpp"
#include "io/sources/frame_source.hpp"
#include "io/formats/frame_result.hpp"

namespace longstream::cli {

struct UserFrameInputs {
  int source_width = 0, source_height = 0;
  std::string source_name;  // io::FrameResult::source_name
  std::optional<pose::Intrinsics> known_intrinsics;  // model pixels
  std::vector<uint8_t> mask;                          // H*W, 1 = keep; empty without --masks
  void apply_to(io::FrameResult& result) const;
};

class UserInputs {
 public:
  // Parses and checks the options (files are read here, before any device work).
  UserInputs(const io::ParsedArgs& args, bool quiet);
  UserFrameInputs for_frame(const io::Frame& frame, int model_width, int model_height);
  // summary.json: "intrinsics" {"used", "given"} and "point_filter".
  void describe(nlohmann::json& summary, const io::PointFilter& filter) const;

 private:
  std::optional<KnownCamera> camera_;
  std::optional<io::FrameMasks> masks_;
  std::string masks_dir_;
};

}  // namespace longstream::cli
