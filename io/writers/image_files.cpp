#include "io/writers/image_files.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "io/formats/atomic_file.hpp"

namespace longstream::io {

namespace {

void check_size(size_t have, size_t want, const char* what) {
  if (have != want)
    throw std::invalid_argument(std::string(what) + ": " + std::to_string(have) + " values, expected " +
                                std::to_string(want));
}

}  // namespace

void write_png(const std::string& path, const cv::Mat& bgr) {
  std::vector<uint8_t> bytes;
  bool ok = false;
  try {
    ok = cv::imencode(".png", bgr, bytes);
  } catch (const cv::Exception& e) {
    throw std::runtime_error("cannot encode " + path + ": " + e.what());
  }
  if (!ok) throw std::runtime_error("cannot encode " + path);
  write_file_atomically(path, std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
}

void write_rgb_png(const std::string& path, std::span<const uint8_t> rgb, int height, int width) {
  check_size(rgb.size(), size_t(height) * size_t(width) * 3, "write_rgb_png");
  cv::Mat img(height, width, CV_8UC3, const_cast<uint8_t*>(rgb.data()));
  cv::Mat bgr;
  cv::cvtColor(img, bgr, cv::COLOR_RGB2BGR);
  write_png(path, bgr);
}

std::vector<uint8_t> plasma_depth_preview(std::span<const float> depth, int height, int width) {
  const size_t n = size_t(height) * size_t(width);
  check_size(depth.size(), n, "plasma_depth_preview");
  float lo = std::numeric_limits<float>::infinity(), hi = -lo;
  for (float d : depth)
    if (std::isfinite(d)) {
      lo = std::min(lo, d);
      hi = std::max(hi, d);
    }
  if (!(hi >= lo)) lo = hi = 0;  // no finite value
  if (hi - lo < 1e-6f) hi = lo + 1e-6f;
  // Colormap index as matplotlib's 256-entry lookup: floor(norm * 256), 1.0 -> 255.
  cv::Mat index(height, width, CV_8UC1);
  cv::Mat invalid(height, width, CV_8UC1, cv::Scalar(0));
  for (size_t p = 0; p < n; ++p) {
    const float d = depth[p];
    int k = 0;
    if (std::isfinite(d)) {
      const float norm = std::clamp((d - lo) / (hi - lo), 0.0f, 1.0f);
      k = std::min(255, int(norm * 256.0f));
    } else {
      invalid.data[p] = 1;
    }
    index.data[p] = uint8_t(k);
  }
  cv::Mat bgr;
  cv::applyColorMap(index, bgr, cv::COLORMAP_PLASMA);
  std::vector<uint8_t> out(3 * n);
  for (size_t p = 0; p < n; ++p)
    for (int c = 0; c < 3; ++c) out[3 * p + c] = invalid.data[p] ? 0 : bgr.data[3 * p + (2 - c)];
  return out;
}

}  // namespace longstream::io
