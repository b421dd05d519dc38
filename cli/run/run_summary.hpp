#pragma once
// summary.json's description of a run (device, kernels, model, input, settings), why it
// ended, and the line printed at the end.
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "cli/run/run_outputs.hpp"
#include "cli/run/run_settings.hpp"
#include "io/sources/frame_source.hpp"
#include "runtime/device.hpp"

namespace longstream::cli {

// Why the loop ended, for summary.json and the exit code.
struct RunEnd {
  std::string stop_reason = "end of input";
  int exit_code = 0;
};

// The keys that describe the run: device, kernels, model, weights_dtype, kv_dtype, input,
// live and settings (with the model input size height x width).
nlohmann::json run_summary(const RunSettings& settings, const vk::Device& device, const std::string& model,
                           const io::FrameSource& source, int height, int width);

// "wrote N frames to OUT (D dropped); latency p50 .., p95 .., max .." on standard error.
void print_final_line(const std::string& out_dir, const RunOutputs& outputs,
                      const std::optional<io::CaptureStats>& stats);

}  // namespace longstream::cli
