#pragma once
// Top-down (x-z) trajectory plot: ground truth vs aligned prediction (eval), or the
// prediction alone (run), with a legend and a scale bar, written as a PNG through OpenCV.
//
// The image is split into bands that never overlap: the title, the legend row, the data
// area and the scale-bar row. Every trajectory point (with its start/end marker) lies
// inside the data area, so none is hidden under the legend or cut at the border.
#include <array>
#include <string>
#include <vector>

namespace longstream::io {

struct TrajectoryPlot {
  std::vector<std::array<double, 3>> ground_truth;  // camera centres (world); may be empty
  std::vector<std::array<double, 3>> prediction;    // aligned camera centres
  std::string prediction_label = "prediction (aligned)";
  std::string title;                                // e.g. "ATE RMSE 0.444 (Sim(3))"
  int size_px = 800;
};

// Pixel rectangle [x0, x1) x [y0, y1).
struct PixelRect {
  int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  bool contains(int x, int y) const { return x >= x0 && x < x1 && y >= y0 && y < y1; }
};

// Where write_trajectory_plot puts things (what the tests check).
struct TrajectoryPlotLayout {
  int size = 0;                // the image is size x size
  int marker_radius = 0;       // start circle / end square half-size
  double pixels_per_metre = 0; // equal on both axes
  std::array<double, 2> origin_px{};  // where world x = 0, z = 0 falls (grid lines)
  PixelRect legend;            // the legend box
  PixelRect data;              // points (and their markers) lie inside
  std::vector<std::array<int, 2>> ground_truth_px, prediction_px;  // finite points, in order
};

TrajectoryPlotLayout layout_trajectory_plot(const TrajectoryPlot& plot);

// A PNG written whole or not at all (write_png); a failed write is a WriteFailed.
void write_trajectory_plot(const std::string& path, const TrajectoryPlot& plot);

}  // namespace longstream::io
