#include "io/writers/run_folder.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "io/formats/npy_file.hpp"

namespace longstream::io {

namespace fs = std::filesystem;

namespace {

// Rows of "i v1 ... vN" (N = `values`) after '#' header lines.
std::map<int64_t, std::vector<float>> read_indexed_rows(const std::string& path, size_t values) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read " + path);
  std::map<int64_t, std::vector<float>> rows;
  std::string line;
  for (size_t no = 1; std::getline(in, line); ++no) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == '#') continue;
    const std::string where = path + " line " + std::to_string(no);
    const char* p = line.data();
    const char* end = p + line.size();
    int64_t index = -1;
    auto r = std::from_chars(p, end, index);
    if (r.ec != std::errc() || index < 0) throw std::runtime_error(where + ": expected a frame index");
    p = r.ptr;
    std::vector<float> v;
    while (p < end) {
      while (p < end && *p == ' ') ++p;
      if (p >= end) break;
      float x = 0;
      r = std::from_chars(p, end, x);
      if (r.ec != std::errc() || !std::isfinite(x)) throw std::runtime_error(where + ": not a finite number");
      v.push_back(x);
      p = r.ptr;
    }
    if (v.size() != values)
      throw std::runtime_error(where + ": expected " + std::to_string(values) + " values after the index, got " +
                               std::to_string(v.size()));
    if (!rows.emplace(index, std::move(v)).second) throw std::runtime_error(where + ": frame " + std::to_string(index) + " repeated");
  }
  return rows;
}

pose::Intrinsics intrinsics_row(const std::vector<float>& v) { return {v[0], v[1], v[2], v[3]}; }

}  // namespace

RunFolder::RunFolder(std::string dir) : dir_(std::move(dir)) {
  const fs::path poses = fs::path(dir_) / "poses";
  if (!fs::is_regular_file(poses / "abs_pose.txt"))
    throw std::runtime_error(dir_ + " is not a run output folder (no poses/abs_pose.txt)");
  const auto abs = read_indexed_rows((poses / "abs_pose.txt").string(), 12);
  const auto intri = read_indexed_rows((poses / "intri.txt").string(), 4);
  std::map<int64_t, std::vector<float>> known;
  if (fs::exists(poses / "intri_known.txt")) known = read_indexed_rows((poses / "intri_known.txt").string(), 4);
  struct Listed {
    int w, h;
    std::string name;
  };
  std::map<int64_t, Listed> listed;
  if (fs::exists(poses / "frames.txt")) {
    has_frame_list_ = true;
    const std::string path = (poses / "frames.txt").string();
    std::ifstream in(path);
    std::string line;
    for (size_t no = 1; std::getline(in, line); ++no) {
      if (line.empty() || line[0] == '#') continue;
      long long i = -1;
      int w = 0, h = 0, used = 0;
      if (std::sscanf(line.c_str(), "%lld %d %d %n", &i, &w, &h, &used) != 3 || i < 0 || w < 0 || h < 0)
        throw std::runtime_error(path + " line " + std::to_string(no) + ": expected 'i width height name'");
      listed[i] = {w, h, line.substr(size_t(used))};
    }
  }
  struct Times {
    size_t source_index;
    double timestamp, capture;
  };
  std::map<int64_t, Times> times;
  if (fs::exists(poses / "frame_times.txt")) {
    const std::string path = (poses / "frame_times.txt").string();
    std::ifstream in(path);
    std::string line;
    for (size_t no = 1; std::getline(in, line); ++no) {
      if (line.empty() || line[0] == '#') continue;
      long long i = -1;
      unsigned long long source = 0;
      double t = 0, capture = 0, latency = 0;
      if (std::sscanf(line.c_str(), "%lld %llu %lf %lf %lf", &i, &source, &t, &capture, &latency) != 5 || i < 0)
        throw std::runtime_error(path + " line " + std::to_string(no) +
                                 ": expected 'frame source_frame timestamp capture_time latency_ms'");
      times[i] = {size_t(source), t, capture};
    }
  }
  for (const auto& [index, row] : abs) {
    RunFrame f;
    f.index = index;
    f.source_index = size_t(index);
    f.timestamp = double(index);
    if (const auto t = times.find(index); t != times.end()) {
      f.source_index = t->second.source_index;
      f.timestamp = t->second.timestamp;
      f.capture_unix_s = t->second.capture;
    }
    f.w2c = pose::CameraW2C::from_3x4(std::array<float, 12>{row[0], row[1], row[2], row[9], row[3], row[4], row[5],
                                                            row[10], row[6], row[7], row[8], row[11]}
                                          .data());
    const auto it = intri.find(index);
    if (it == intri.end()) throw std::runtime_error((poses / "intri.txt").string() + ": no line for frame " + std::to_string(index));
    f.predicted = intrinsics_row(it->second);
    // Frames without a line had no known intrinsics (the prediction was used).
    if (const auto k = known.find(index); k != known.end()) f.known = intrinsics_row(k->second);
    char name[32];
    std::snprintf(name, sizeof name, "frame_%06lld", static_cast<long long>(index));
    f.source_name = name;
    if (has_frame_list_) {
      const auto l = listed.find(index);
      if (l == listed.end())
        throw std::runtime_error((poses / "frames.txt").string() + ": no line for frame " + std::to_string(index));
      f.source_width = l->second.w;
      f.source_height = l->second.h;
      if (!l->second.name.empty()) f.source_name = l->second.name;
    }
    frames_.push_back(f);
  }
  if (frames_.empty()) throw std::runtime_error((poses / "abs_pose.txt").string() + ": no frames");
}

std::string RunFolder::path(const char* sub, int64_t index, const char* ext) const {
  char name[48];
  std::snprintf(name, sizeof name, "frame_%06lld.%s", static_cast<long long>(index), ext);
  return (fs::path(dir_) / sub / name).string();
}

std::vector<float> RunFolder::depth(int64_t index, int& height, int& width) const {
  const std::string p = path("depth/dpt", index, "npy");
  if (!fs::exists(p)) throw std::runtime_error(p + ": missing (was the run --poses-only?)");
  auto a = read_npy(p);
  if (a.shape.size() != 2 || a.shape[0] <= 0 || a.shape[1] <= 0 || a.shape[0] > 100000 || a.shape[1] > 100000)
    throw std::runtime_error(p + ": expected an H x W depth map");
  height = int(a.shape[0]);
  width = int(a.shape[1]);
  return std::vector<float>(a.values.begin(), a.values.end());
}

bool RunFolder::has_depth(int64_t index) const { return fs::exists(path("depth/dpt", index, "npy")); }
bool RunFolder::has_rgb(int64_t index) const { return fs::exists(path("images/rgb", index, "png")); }

bool RunFolder::has_depth_confidence(int64_t index) const { return fs::exists(path("depth/dpt_conf", index, "npy")); }

std::vector<float> RunFolder::depth_confidence(int64_t index, int height, int width) const {
  const std::string p = path("depth/dpt_conf", index, "npy");
  if (!fs::exists(p)) throw std::runtime_error(p + ": missing; the confidence filters need depth/dpt_conf/");
  auto a = read_npy(p);
  if (a.shape != std::vector<int64_t>{height, width})
    throw std::runtime_error(p + ": expected " + std::to_string(height) + " x " + std::to_string(width));
  return std::vector<float>(a.values.begin(), a.values.end());
}

std::vector<uint8_t> RunFolder::rgb(int64_t index, int height, int width) const {
  const std::string p = path("images/rgb", index, "png");
  const cv::Mat bgr = cv::imread(p, cv::IMREAD_COLOR);
  if (bgr.empty()) throw std::runtime_error(p + ": missing or not an image");
  if (bgr.rows != height || bgr.cols != width)
    throw std::runtime_error(p + ": is " + std::to_string(bgr.cols) + "x" + std::to_string(bgr.rows) + ", the depth " +
                             std::to_string(width) + "x" + std::to_string(height));
  cv::Mat rgb;
  cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
  return std::vector<uint8_t>(rgb.data, rgb.data + size_t(height) * size_t(width) * 3);
}

}  // namespace longstream::io
