#pragma once
// `longstream export OUT --mcap FILE`: a finished run's frames as the ROS 2 recording that
// `run --mcap` writes (io/writers/mcap_recording.hpp, docs/robotics.md), from its folder:
// poses, intrinsics (known ones where the run had them, or the export's --intrinsics /
// --calibration), and, where the run wrote per-frame files, the model input
// (images/rgb/), depth (depth/dpt/, masked pixels 0), confidence (depth/dpt_conf/) and the
// points unprojected from the depth (pixels of depth 0 and the export's --masks and
// confidence filters left out). Stamps: poses/frame_times.txt's capture times for a live
// run (summary.json "live"), else its timestamps for a video, an image's position / --fps.
#include <optional>

#include <nlohmann/json.hpp>

#include "cli/export_options.hpp"
#include "io/sources/frame_masks.hpp"
#include "io/writers/mcap_recording.hpp"
#include "io/writers/run_folder.hpp"

namespace longstream::cli {

// Whether the run folder holds a live run (summary.json's "live"; false without one).
bool run_folder_is_live(const io::RunFolder& run);

// Writes the recording; returns what McapRecording::finish reports.
nlohmann::json export_mcap(const io::RunFolder& run, const io::McapRecordingOptions& options,
                           std::optional<KnownCamera>& known, const std::optional<io::FrameMasks>& masks);

}  // namespace longstream::cli
