#include "cli/outputs/trajectory_plot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace longstream::cli {

namespace {

const cv::Scalar kGtColour(180, 119, 31);    // #1f77b4 (BGR)
const cv::Scalar kPredColour(40, 39, 214);   // #d62728
const cv::Scalar kInk(40, 40, 40);
const cv::Scalar kGrid(225, 225, 225);

// 1, 2 or 5 times a power of ten, close to `target`.
double nice_length(double target) {
  if (!(target > 0)) return 1;
  const double p = std::pow(10.0, std::floor(std::log10(target)));
  for (double m : {5.0, 2.0, 1.0})
    if (m * p <= target) return m * p;
  return p;
}

std::string format_length(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%g m", v);
  return buf;
}

}  // namespace

void write_trajectory_plot(const std::string& path, const TrajectoryPlot& plot) {
  const int size = std::max(200, plot.size_px);
  const int margin = size / 12, top = size / 10;
  cv::Mat img(size, size, CV_8UC3, cv::Scalar(255, 255, 255));

  double xmin = std::numeric_limits<double>::infinity(), xmax = -xmin, zmin = xmin, zmax = -xmin;
  for (const auto* traj : {&plot.ground_truth, &plot.prediction})
    for (const auto& p : *traj) {
      if (!std::isfinite(p[0]) || !std::isfinite(p[2])) continue;
      xmin = std::min(xmin, p[0]);
      xmax = std::max(xmax, p[0]);
      zmin = std::min(zmin, p[2]);
      zmax = std::max(zmax, p[2]);
    }
  if (!(xmax >= xmin)) xmin = xmax = zmin = zmax = 0;
  const double extent = std::max({xmax - xmin, zmax - zmin, 1e-6});
  const int area = size - 2 * margin;
  const double scale = (area - top) / extent;  // pixels per metre, equal on both axes
  const double cx = 0.5 * (xmin + xmax), cz = 0.5 * (zmin + zmax);
  const cv::Point2d centre(size / 2.0, top + (size - top) / 2.0);
  auto to_px = [&](const std::array<double, 3>& p) {
    // x to the right, z (forward) up the image.
    return cv::Point(int(std::lround(centre.x + (p[0] - cx) * scale)),
                     int(std::lround(centre.y - (p[2] - cz) * scale)));
  };

  // Grid at the scale-bar spacing.
  const double step = nice_length(extent / 5);
  for (double gx = std::floor((cx - size / scale) / step) * step; gx <= cx + size / scale; gx += step) {
    const int px = int(std::lround(centre.x + (gx - cx) * scale));
    if (px >= 0 && px < size) cv::line(img, {px, top}, {px, size - 1}, kGrid, 1);
  }
  for (double gz = std::floor((cz - size / scale) / step) * step; gz <= cz + size / scale; gz += step) {
    const int py = int(std::lround(centre.y - (gz - cz) * scale));
    if (py >= top && py < size) cv::line(img, {0, py}, {size - 1, py}, kGrid, 1);
  }

  auto draw = [&](const std::vector<std::array<double, 3>>& traj, const cv::Scalar& colour) {
    std::vector<cv::Point> pts;
    for (const auto& p : traj)
      if (std::isfinite(p[0]) && std::isfinite(p[2])) pts.push_back(to_px(p));
    if (pts.empty()) return;
    if (pts.size() > 1) cv::polylines(img, pts, false, colour, 2, cv::LINE_AA);
    cv::circle(img, pts.front(), 5, colour, cv::FILLED, cv::LINE_AA);       // start
    cv::rectangle(img, pts.back() - cv::Point(4, 4), pts.back() + cv::Point(4, 4), colour, cv::FILLED);  // end
  };
  draw(plot.ground_truth, kGtColour);
  draw(plot.prediction, kPredColour);

  const double font = size / 1600.0;
  const int thick = std::max(1, size / 800);
  // Title.
  cv::putText(img, plot.title.empty() ? "Trajectory (top-down x-z)" : plot.title, {margin / 2, top / 2},
              cv::FONT_HERSHEY_SIMPLEX, font * 1.3, kInk, thick + 1, cv::LINE_AA);
  // Legend (top right).
  const int lx = size - margin / 2 - int(size * 0.36), ly = top + margin / 2;
  const int box_top = plot.ground_truth.empty() ? ly + 8 : ly - 22;  // no ground-truth row
  cv::rectangle(img, {lx - 10, box_top}, {size - margin / 2, ly + 72}, cv::Scalar(255, 255, 255), cv::FILLED);
  cv::rectangle(img, {lx - 10, box_top}, {size - margin / 2, ly + 72}, kInk, 1);
  cv::circle(img, {lx + 8, ly + 54}, 5, kInk, cv::FILLED, cv::LINE_AA);
  cv::rectangle(img, {lx + 28, ly + 50}, {lx + 36, ly + 58}, kInk, cv::FILLED);
  cv::putText(img, "start / end", {lx + 50, ly + 60}, cv::FONT_HERSHEY_SIMPLEX, font, kInk, thick, cv::LINE_AA);
  if (!plot.ground_truth.empty()) {
    cv::line(img, {lx, ly - 6}, {lx + 40, ly - 6}, kGtColour, 3, cv::LINE_AA);
    cv::putText(img, "ground truth", {lx + 50, ly}, cv::FONT_HERSHEY_SIMPLEX, font, kInk, thick, cv::LINE_AA);
  }
  cv::line(img, {lx, ly + 24}, {lx + 40, ly + 24}, kPredColour, 3, cv::LINE_AA);
  cv::putText(img, plot.prediction_label, {lx + 50, ly + 30}, cv::FONT_HERSHEY_SIMPLEX, font, kInk, thick,
              cv::LINE_AA);
  // Scale bar (bottom left) and axis hint.
  const int bar_px = int(std::lround(step * scale));
  const int bx = margin / 2, by = size - margin / 2;
  cv::line(img, {bx, by}, {bx + bar_px, by}, kInk, 3);
  cv::line(img, {bx, by - 6}, {bx, by + 6}, kInk, 2);
  cv::line(img, {bx + bar_px, by - 6}, {bx + bar_px, by + 6}, kInk, 2);
  cv::putText(img, format_length(step), {bx, by - 12}, cv::FONT_HERSHEY_SIMPLEX, font, kInk, thick, cv::LINE_AA);
  cv::putText(img, "x right, z forward (up)", {size - int(size * 0.42), size - margin / 2},
              cv::FONT_HERSHEY_SIMPLEX, font * 0.9, kInk, thick, cv::LINE_AA);

  bool ok = false;
  try {
    ok = cv::imwrite(path, img);
  } catch (const cv::Exception& e) {
    throw std::runtime_error("cannot write " + path + ": " + e.what());
  }
  if (!ok) throw std::runtime_error("cannot write " + path);
}

}  // namespace longstream::cli
