#pragma once
// Top-down (x-z) trajectory plot: ground truth vs aligned prediction (eval), or the
// prediction alone (run), with a legend and a scale bar, written as a PNG through OpenCV.
#include <array>
#include <string>
#include <vector>

namespace longstream::cli {

struct TrajectoryPlot {
  std::vector<std::array<double, 3>> ground_truth;  // camera centres (world); may be empty
  std::vector<std::array<double, 3>> prediction;    // aligned camera centres
  std::string prediction_label = "prediction (aligned)";
  std::string title;                                // e.g. "ATE RMSE 0.444 (Sim(3))"
  int size_px = 800;
};

// Throws std::runtime_error when the file cannot be written.
void write_trajectory_plot(const std::string& path, const TrajectoryPlot& plot);

}  // namespace longstream::cli
