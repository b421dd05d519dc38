#include "cli/run/run_summary.hpp"

#include <cstdio>
#include <iostream>

#include "io/options/session_options.hpp"

namespace longstream::cli {

nlohmann::json run_summary(const RunSettings& s, const vk::Device& device, const std::string& model,
                           const io::FrameSource& source, int height, int width) {
  nlohmann::json summary;
  summary["device"] = device.caps().name;
  for (const auto& [key, value] : device.kernel_policy().fields()) summary["kernels"][key] = value;
  summary["model"] = model;
  summary["weights_dtype"] = graph::dtype_name(s.device.weights_dtype);
  summary["kv_dtype"] = graph::dtype_name(s.device.kv_dtype);
  summary["input"] = source.description();
  summary["live"] = s.live;
  const stream::SessionOptions& o = s.session;
  summary["settings"] = {{"mode", io::mode_name(o.mode)},
                         {"attention", io::attention_name(o.attention)},
                         {"window", o.window},
                         {"keyframe_stride", o.keyframe_stride},
                         {"refresh", o.refresh},
                         {"size", s.source.size},
                         {"stride", s.source.stride},
                         {"max_frames", s.source.max_frames},
                         {"drop", s.live && s.drop},
                         {"stall_timeout_s", s.stall_timeout_s},
                         {"reconnect", s.reconnect},
                         {"reconnect_after_s", s.reconnect_after_s},
                         {"gap_keyframe_s", s.gap_keyframe_s},
                         {"frame_files", s.frame_files},
                         {"model_input", {{"height", int64_t(height)}, {"width", int64_t(width)}}}};
  return summary;
}

void print_final_line(const std::string& out_dir, const RunOutputs& outputs,
                      const std::optional<io::CaptureStats>& stats) {
  std::cerr << "wrote " << outputs.frames() << " frames to " << out_dir;
  if (stats) std::cerr << " (" << stats->dropped << " dropped)";
  const LatencyStats& latency = outputs.latency();
  char text[96];
  std::snprintf(text, sizeof text, "; latency p50 %.0f ms, p95 %.0f ms, max %.0f ms", latency.percentile(50),
                latency.percentile(95), latency.max());
  std::cerr << text << "\n";
}

}  // namespace longstream::cli
