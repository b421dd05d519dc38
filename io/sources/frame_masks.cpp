#include "io/sources/frame_masks.hpp"

#include <algorithm>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <stdexcept>

namespace longstream::io {

namespace fs = std::filesystem;

FrameMasks::FrameMasks(std::string dir) : dir_(std::move(dir)) {
  std::error_code ec;
  if (!fs::is_directory(dir_, ec)) throw std::runtime_error("--masks " + dir_ + ": not a folder");
}

std::string FrameMasks::find(const std::string& source_path, std::vector<std::string>* tried) const {
  const fs::path src(source_path);
  const std::string stem = src.stem().string(), ext = src.extension().string();
  const std::string parent = src.has_parent_path() ? src.parent_path().filename().string() : "";
  std::vector<std::string> names = {stem + ".png"};
  if (!ext.empty() && ext != ".png") names.push_back(stem + ext);
  if (!ext.empty()) names.push_back(stem + ext + ".png");
  names.push_back(stem + ".jpg");
  if (!parent.empty()) {
    const std::string p = parent + "__" + stem;
    names.push_back(p + ".png");
    if (!ext.empty() && ext != ".png") names.push_back(p + ext);
    if (!ext.empty()) names.push_back(p + ext + ".png");
  }
  for (const auto& n : names) {
    const fs::path candidate = fs::path(dir_) / n;
    std::error_code ec;
    if (fs::is_regular_file(candidate, ec)) return candidate.string();
    if (tried) tried->push_back(n);
  }
  return "";
}

std::vector<uint8_t> resize_mask_nearest(const std::vector<uint8_t>& mask, int w, int h, int ow, int oh) {
  if (w <= 0 || h <= 0 || ow <= 0 || oh <= 0 || mask.size() != size_t(w) * size_t(h))
    throw std::invalid_argument("resize_mask_nearest: inconsistent sizes");
  std::vector<uint8_t> out(size_t(ow) * size_t(oh));
  for (int y = 0; y < oh; ++y) {
    const int sy = std::min(h - 1, int((int64_t(y) * h) / oh));
    for (int x = 0; x < ow; ++x) {
      const int sx = std::min(w - 1, int((int64_t(x) * w) / ow));
      out[size_t(y) * size_t(ow) + size_t(x)] = mask[size_t(sy) * size_t(w) + size_t(sx)] != 0;
    }
  }
  return out;
}

std::vector<uint8_t> FrameMasks::load(const std::string& source_path, int source_width, int source_height,
                                      int model_width, int model_height) const {
  std::vector<std::string> tried;
  const std::string path = find(source_path, &tried);
  if (path.empty()) {
    std::string list;
    for (const auto& t : tried) list += (list.empty() ? "" : ", ") + t;
    throw std::runtime_error("--masks: no mask for " + source_path + " in " + dir_ + " (tried " + list + ")");
  }
  const cv::Mat m = cv::imread(path, cv::IMREAD_GRAYSCALE);
  if (m.empty()) throw std::runtime_error("--masks: cannot read " + path + " as an image");
  std::vector<uint8_t> pixels(size_t(m.rows) * size_t(m.cols));
  for (int y = 0; y < m.rows; ++y)
    for (int x = 0; x < m.cols; ++x) pixels[size_t(y) * size_t(m.cols) + size_t(x)] = m.at<uint8_t>(y, x) != 0;
  if (m.cols == model_width && m.rows == model_height) return pixels;
  if (m.cols == source_width && m.rows == source_height)
    return resize_mask_nearest(pixels, m.cols, m.rows, model_width, model_height);
  throw std::runtime_error("--masks: " + path + " is " + std::to_string(m.cols) + "x" + std::to_string(m.rows) +
                           "; expected the image's size " + std::to_string(source_width) + "x" +
                           std::to_string(source_height) + " or the model input's " + std::to_string(model_width) +
                           "x" + std::to_string(model_height));
}

}  // namespace longstream::io
