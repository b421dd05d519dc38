#include "cli/dataset/camera_yaml.hpp"

#include <cmath>
#include <filesystem>
#include <opencv2/core.hpp>
#include <vector>

#include "cli/dataset/dataset_layout.hpp"

namespace longstream::cli {

namespace {

cv::FileStorage open_yaml(const std::string& path) {
  try {
    cv::FileStorage fs(path, cv::FileStorage::READ | cv::FileStorage::FORMAT_YAML);
    if (!fs.isOpened()) throw DatasetError(path + ": cannot open");
    return fs;
  } catch (const cv::Exception& e) {
    throw DatasetError(path + ": not an OpenCV YAML file (" + e.msg + ")");
  }
}

std::vector<std::string> read_names(const cv::FileStorage& fs, const std::string& path) {
  const cv::FileNode names = fs["names"];
  if (names.empty() || !names.isSeq()) throw DatasetError(path + ": no 'names' list");
  std::vector<std::string> out;
  for (const auto& n : names) {
    if (!n.isString()) throw DatasetError(path + ": every entry of 'names' must be a quoted string");
    out.push_back(n.string());
  }
  return out;
}

// A rows x cols matrix of finite values (row-major).
std::vector<double> read_matrix(const cv::FileStorage& fs, const std::string& key, int rows, int cols,
                                const std::string& path) {
  cv::Mat m;
  try {
    fs[key] >> m;
  } catch (const cv::Exception& e) {
    throw DatasetError(path + ": " + key + " is not a matrix (" + e.msg + ")");
  }
  if (m.empty()) throw DatasetError(path + ": no " + key);
  if (m.channels() != 1 || int(m.total()) != rows * cols || !(m.rows == rows || m.cols == rows))
    throw DatasetError(path + ": " + key + " must be " + std::to_string(rows) + "x" + std::to_string(cols));
  cv::Mat d;
  m.convertTo(d, CV_64F);
  std::vector<double> v(d.begin<double>(), d.end<double>());
  for (double x : v)
    if (!std::isfinite(x)) throw DatasetError(path + ": " + key + " has a non-finite value");
  return v;
}

}  // namespace

std::map<std::string, GtCamera> read_gt_cameras(const std::string& extri_path, const std::string& intri_path) {
  std::map<std::string, GtCamera> out;
  {
    const cv::FileStorage fs = open_yaml(extri_path);
    for (const auto& name : read_names(fs, extri_path)) {
      GtCamera c;
      const auto R = read_matrix(fs, "Rot_" + name, 3, 3, extri_path);
      const auto t = read_matrix(fs, "T_" + name, 3, 1, extri_path);
      std::copy(R.begin(), R.end(), c.R.begin());
      std::copy(t.begin(), t.end(), c.t.begin());
      out[name] = c;
    }
  }
  std::error_code ec;
  if (!std::filesystem::is_regular_file(intri_path, ec)) return out;
  const cv::FileStorage fs = open_yaml(intri_path);
  for (const auto& name : read_names(fs, intri_path)) {
    auto it = out.find(name);
    if (it == out.end()) continue;  // intrinsics of a camera without extrinsics: unused
    const auto K = read_matrix(fs, "K_" + name, 3, 3, intri_path);
    eval::Mat3d k;
    std::copy(K.begin(), K.end(), k.begin());
    if (!(k[0] > 0) || !(k[4] > 0)) throw DatasetError(intri_path + ": K_" + name + " has a focal length <= 0");
    it->second.K = k;
  }
  return out;
}

}  // namespace longstream::cli
