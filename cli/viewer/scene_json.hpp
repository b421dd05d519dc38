#pragma once
// The parts of Scene::describe() both scene kinds write the same way.
#include <string>

#include <nlohmann/json.hpp>

#include "engine/pose/camera.hpp"

namespace longstream::cli::viewer {

// {"index", "c2w": 16 values row-major (OpenCV camera axes), "fx", "fy", "cx", "cy"}.
nlohmann::json camera_json(int64_t index, const pose::CameraW2C& w2c, const pose::Intrinsics& K);

// The figures the page shows from a run's summary.json (those present): frames, FPS,
// latency, dropped frames, device, model, mode, point counts, how the run ended.
nlohmann::json summary_figures(const nlohmann::json& summary);

// The run folder's own name for the page ("out" of "runs/out/").
std::string folder_name(const std::string& dir);

}  // namespace longstream::cli::viewer
