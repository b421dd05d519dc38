#include "benchmarks/cost_plot.hpp"

#include <algorithm>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

namespace longstream::bench {
namespace {

const cv::Scalar kColours[] = {{200, 90, 30}, {40, 40, 220}, {60, 160, 60}, {160, 60, 160}};

// One panel: y(frame) for every curve, with axes labels and the max value.
void panel(cv::Mat& img, cv::Rect area, const std::vector<CostCurve>& curves, bool latency, const std::string& name) {
  cv::rectangle(img, area, {0, 0, 0}, 1);
  double ymax = 1e-9;
  size_t n = 1;
  for (const auto& c : curves)
    for (const auto& s : c.stats->samples()) {
      ymax = std::max(ymax, latency ? s.latency_ms : double(s.cached_tokens));
      n = std::max(n, c.stats->samples().size());
    }
  for (size_t ci = 0; ci < curves.size(); ++ci) {
    std::vector<cv::Point> pts;
    for (const auto& s : curves[ci].stats->samples()) {
      double v = latency ? s.latency_ms : double(s.cached_tokens);
      pts.emplace_back(area.x + int(double(s.frame) / double(n) * area.width),
                       area.y + area.height - int(v / ymax * (area.height - 10)));
    }
    cv::polylines(img, pts, false, kColours[ci % 4], 1, cv::LINE_AA);
  }
  char label[96];
  std::snprintf(label, sizeof label, "%s (max %.4g)", name.c_str(), ymax);
  cv::putText(img, label, {area.x + 6, area.y + 16}, cv::FONT_HERSHEY_SIMPLEX, 0.45, {0, 0, 0}, 1, cv::LINE_AA);
  std::snprintf(label, sizeof label, "frame (0 .. %zu)", n);
  cv::putText(img, label, {area.x + area.width - 140, area.y + area.height + 16}, cv::FONT_HERSHEY_SIMPLEX, 0.4,
              {0, 0, 0}, 1, cv::LINE_AA);
}

}  // namespace

bool cost_plot_available() { return true; }

void write_cost_plot(const std::string& path, const std::vector<CostCurve>& curves, const std::string& title) {
  cv::Mat img(520, 900, CV_8UC3, cv::Scalar(255, 255, 255));
  cv::putText(img, title, {20, 24}, cv::FONT_HERSHEY_SIMPLEX, 0.55, {0, 0, 0}, 1, cv::LINE_AA);
  panel(img, {60, 40, 800, 190}, curves, true, "latency per frame (ms)");
  panel(img, {60, 270, 800, 190}, curves, false, "KV cache occupancy (tokens per layer)");
  for (size_t ci = 0; ci < curves.size(); ++ci) {
    int y = 495, x = 60 + int(ci) * 300;
    cv::line(img, {x, y - 4}, {x + 30, y - 4}, kColours[ci % 4], 2);
    cv::putText(img, curves[ci].label, {x + 36, y}, cv::FONT_HERSHEY_SIMPLEX, 0.45, {0, 0, 0}, 1, cv::LINE_AA);
  }
  if (!cv::imwrite(path, img)) throw std::runtime_error("cannot write " + path);
}

}  // namespace longstream::bench
