#include "io/writers/trajectory_plot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

#include <opencv2/imgproc.hpp>

#include "io/writers/image_files.hpp"

namespace longstream::io {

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

bool finite_xz(const std::array<double, 3>& p) { return std::isfinite(p[0]) && std::isfinite(p[2]); }

// Sizes shared by the layout and the drawing.
struct Metrics {
  int size, margin, title_h, legend_h, bottom_h, marker;
  double font;
  int thick;
  explicit Metrics(int size_px)
      : size(std::max(200, size_px)), margin(size / 24), title_h(size / 14), legend_h(size / 20),
        bottom_h(size / 12), marker(5), font(size / 1600.0), thick(std::max(1, size / 800)) {}
};

// The legend's entries, left to right.
struct LegendEntry {
  std::string label;
  cv::Scalar colour;
  int kind;  // 0 line, 1 start/end markers
};

std::vector<LegendEntry> legend_entries(const TrajectoryPlot& plot) {
  std::vector<LegendEntry> e;
  if (!plot.ground_truth.empty()) e.push_back({"ground truth", kGtColour, 0});
  e.push_back({plot.prediction_label, kPredColour, 0});
  e.push_back({"start / end", kInk, 1});
  return e;
}

constexpr int kSymbolW = 40, kGap = 10, kEntryGap = 24, kPad = 10;

int entry_width(const LegendEntry& e, const Metrics& m) {
  int base = 0;
  const cv::Size t = cv::getTextSize(e.label, cv::FONT_HERSHEY_SIMPLEX, m.font, m.thick, &base);
  return kSymbolW + kGap + t.width;
}

}  // namespace

TrajectoryPlotLayout layout_trajectory_plot(const TrajectoryPlot& plot) {
  const Metrics m(plot.size_px);
  TrajectoryPlotLayout l;
  l.size = m.size;
  l.marker_radius = m.marker;
  // Legend row under the title, right-aligned (as wide as its entries need, at most the image).
  int width = 2 * kPad;
  const auto entries = legend_entries(plot);
  for (size_t i = 0; i < entries.size(); ++i) width += entry_width(entries[i], m) + (i ? kEntryGap : 0);
  width = std::min(width, m.size - 2 * m.margin);
  l.legend = {m.size - m.margin - width, m.title_h, m.size - m.margin, m.title_h + m.legend_h};
  // The data area: below the legend, above the scale bar, inset by the marker size so the
  // markers stay inside it too.
  l.data = {m.margin, l.legend.y1 + m.margin / 2, m.size - m.margin, m.size - m.bottom_h};
  const int inset = m.marker + 2;
  const double area_w = l.data.x1 - l.data.x0 - 2 * inset - 1, area_h = l.data.y1 - l.data.y0 - 2 * inset - 1;

  double xmin = std::numeric_limits<double>::infinity(), xmax = -xmin, zmin = xmin, zmax = -xmin;
  for (const auto* traj : {&plot.ground_truth, &plot.prediction})
    for (const auto& p : *traj) {
      if (!finite_xz(p)) continue;
      xmin = std::min(xmin, p[0]);
      xmax = std::max(xmax, p[0]);
      zmin = std::min(zmin, p[2]);
      zmax = std::max(zmax, p[2]);
    }
  if (!(xmax >= xmin)) xmin = xmax = zmin = zmax = 0;
  // Pixels per metre, equal on both axes; the larger extent fills its side.
  // (A single point, or none: one metre fills the area.)
  const double span_x = xmax - xmin, span_z = zmax - zmin;
  const double scale = std::max(span_x, span_z) > 0
                           ? std::min(span_x > 0 ? area_w / span_x : 1e300, span_z > 0 ? area_h / span_z : 1e300)
                           : std::min(area_w, area_h);
  l.pixels_per_metre = scale;
  const double cx = 0.5 * (xmin + xmax), cz = 0.5 * (zmin + zmax);
  const double px0 = 0.5 * (l.data.x0 + l.data.x1 - 1), py0 = 0.5 * (l.data.y0 + l.data.y1 - 1);
  auto to_px = [&](const std::array<double, 3>& p) {
    // x to the right, z (forward) up the image.
    return std::array<int, 2>{int(std::lround(px0 + (p[0] - cx) * scale)), int(std::lround(py0 - (p[2] - cz) * scale))};
  };
  l.origin_px = {px0 - cx * scale, py0 + cz * scale};
  for (const auto& p : plot.ground_truth)
    if (finite_xz(p)) l.ground_truth_px.push_back(to_px(p));
  for (const auto& p : plot.prediction)
    if (finite_xz(p)) l.prediction_px.push_back(to_px(p));
  return l;
}

void write_trajectory_plot(const std::string& path, const TrajectoryPlot& plot) {
  const Metrics m(plot.size_px);
  const TrajectoryPlotLayout l = layout_trajectory_plot(plot);
  const int size = m.size;
  cv::Mat img(size, size, CV_8UC3, cv::Scalar(255, 255, 255));

  // Scale-bar length: about a fifth of the data area's width.
  const double data_w = l.data.x1 - l.data.x0;
  const double px_per_m = l.pixels_per_metre;
  const double step = px_per_m > 0 ? nice_length(data_w / 5 / px_per_m) : 1;

  // Grid at the scale-bar spacing (through the world origin), inside the data area only.
  if (px_per_m > 0 && step * px_per_m >= 8) {
    const auto& anchor = l.origin_px;
    const double sp = step * px_per_m;
    for (double x = anchor[0] - std::floor((anchor[0] - l.data.x0) / sp) * sp; x < l.data.x1; x += sp)
      cv::line(img, {int(std::lround(x)), l.data.y0}, {int(std::lround(x)), l.data.y1 - 1}, kGrid, 1);
    for (double y = anchor[1] - std::floor((anchor[1] - l.data.y0) / sp) * sp; y < l.data.y1; y += sp)
      cv::line(img, {l.data.x0, int(std::lround(y))}, {l.data.x1 - 1, int(std::lround(y))}, kGrid, 1);
  }

  auto draw = [&](const std::vector<std::array<int, 2>>& px, const cv::Scalar& colour) {
    if (px.empty()) return;
    std::vector<cv::Point> pts;
    for (const auto& p : px) pts.emplace_back(p[0], p[1]);
    if (pts.size() > 1) cv::polylines(img, pts, false, colour, 2, cv::LINE_AA);
    const int r = l.marker_radius;
    cv::circle(img, pts.front(), r, colour, cv::FILLED, cv::LINE_AA);  // start
    cv::rectangle(img, pts.back() - cv::Point(r - 1, r - 1), pts.back() + cv::Point(r - 1, r - 1), colour,
                  cv::FILLED);  // end
  };
  draw(l.ground_truth_px, kGtColour);
  draw(l.prediction_px, kPredColour);

  // Title.
  cv::putText(img, plot.title.empty() ? "Trajectory (top-down x-z)" : plot.title, {m.margin, m.title_h * 2 / 3},
              cv::FONT_HERSHEY_SIMPLEX, m.font * 1.3, kInk, m.thick + 1, cv::LINE_AA);
  // Legend row.
  cv::rectangle(img, {l.legend.x0, l.legend.y0}, {l.legend.x1 - 1, l.legend.y1 - 1}, cv::Scalar(255, 255, 255),
                cv::FILLED);
  cv::rectangle(img, {l.legend.x0, l.legend.y0}, {l.legend.x1 - 1, l.legend.y1 - 1}, kInk, 1);
  const int mid = (l.legend.y0 + l.legend.y1) / 2;
  int x = l.legend.x0 + kPad;
  for (const auto& e : legend_entries(plot)) {
    if (e.kind == 0) {
      cv::line(img, {x, mid}, {x + kSymbolW, mid}, e.colour, 3, cv::LINE_AA);
    } else {
      cv::circle(img, {x + 8, mid}, 5, e.colour, cv::FILLED, cv::LINE_AA);
      cv::rectangle(img, {x + 24, mid - 4}, {x + 32, mid + 4}, e.colour, cv::FILLED);
    }
    cv::putText(img, e.label, {x + kSymbolW + kGap, mid + 6}, cv::FONT_HERSHEY_SIMPLEX, m.font, kInk, m.thick,
                cv::LINE_AA);
    x += entry_width(e, m) + kEntryGap;
  }
  // Scale bar (bottom left) and axis hint (bottom right), below the data area.
  const int bar_px = int(std::lround(step * px_per_m));
  const int bx = m.margin, by = size - m.bottom_h / 3;
  if (bar_px > 0) {
    cv::line(img, {bx, by}, {bx + bar_px, by}, kInk, 3);
    cv::line(img, {bx, by - 6}, {bx, by + 6}, kInk, 2);
    cv::line(img, {bx + bar_px, by - 6}, {bx + bar_px, by + 6}, kInk, 2);
    cv::putText(img, format_length(step), {bx, by - 12}, cv::FONT_HERSHEY_SIMPLEX, m.font, kInk, m.thick,
                cv::LINE_AA);
  }
  cv::putText(img, "x right, z forward (up)", {size - int(size * 0.42), by}, cv::FONT_HERSHEY_SIMPLEX, m.font * 0.9,
              kInk, m.thick, cv::LINE_AA);

  write_png(path, img);
}

}  // namespace longstream::io
