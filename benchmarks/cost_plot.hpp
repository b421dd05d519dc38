#pragma once
// PNG plot of per-frame latency and KV-cache occupancy against frame index, one curve
// per benchmark configuration (cost vs sequence length).
#include <string>
#include <vector>

#include "benchmarks/frame_stats.hpp"

namespace longstream::bench {

struct CostCurve {
  std::string label;
  const FrameStats* stats = nullptr;
};

// False in a build without OpenCV (-DLONGSTREAM_WITH_OPENCV=OFF), where write_cost_plot throws.
bool cost_plot_available();
void write_cost_plot(const std::string& path, const std::vector<CostCurve>& curves, const std::string& title);

}  // namespace longstream::bench
