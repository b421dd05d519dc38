#include "cli/dataset/gt_maps.hpp"

#include <cstdlib>
#include <mutex>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "cli/dataset/dataset_layout.hpp"
#include "io/formats/npy_file.hpp"

namespace longstream::cli {

namespace {

void enable_openexr() {
  // OpenCV reads the variable once, at the first EXR it decodes; it must be set before.
  static std::once_flag once;
  std::call_once(once, [] { ::setenv("OPENCV_IO_ENABLE_OPENEXR", "1", 1); });
}

cv::Mat imread_checked(const std::string& path, int flags, const char* what) {
  cv::Mat m;
  try {
    m = cv::imread(path, flags);
  } catch (const cv::Exception& e) {
    throw DatasetError(path + ": cannot read " + what + " (" + e.msg + ")");
  }
  if (m.empty()) throw DatasetError(path + ": cannot read " + what);
  return m;
}

}  // namespace

eval::Map2D<float> read_depth_exr(const std::string& path) {
  enable_openexr();
  cv::Mat m = imread_checked(path, cv::IMREAD_ANYDEPTH, "ground-truth depth (expected a float OpenEXR image)");
  if (m.channels() != 1) throw DatasetError(path + ": ground-truth depth must have one channel");
  cv::Mat f;
  m.convertTo(f, CV_32F);
  eval::Map2D<float> out{f.rows, f.cols, {}};
  out.values.resize(size_t(f.rows) * size_t(f.cols));
  for (int y = 0; y < f.rows; ++y) {
    const float* row = f.ptr<float>(y);
    std::copy(row, row + f.cols, out.values.begin() + ptrdiff_t(size_t(y) * size_t(f.cols)));
  }
  return out;
}

eval::Map2D<uint8_t> read_grey_mask(const std::string& path) {
  cv::Mat m = imread_checked(path, cv::IMREAD_GRAYSCALE, "sky mask");
  eval::Map2D<uint8_t> out{m.rows, m.cols, {}};
  out.values.resize(size_t(m.rows) * size_t(m.cols));
  for (int y = 0; y < m.rows; ++y) {
    const uint8_t* row = m.ptr<uint8_t>(y);
    std::copy(row, row + m.cols, out.values.begin() + ptrdiff_t(size_t(y) * size_t(m.cols)));
  }
  return out;
}

eval::Map2D<float> read_depth_npy(const std::string& path) {
  io::NpyArray a;
  try {
    a = io::read_npy(path);
  } catch (const std::runtime_error& e) {
    throw DatasetError(e.what());
  }
  if (a.shape.size() != 2 || a.shape[0] <= 0 || a.shape[1] <= 0 || a.shape[0] > (1 << 20) || a.shape[1] > (1 << 20))
    throw DatasetError(path + ": predicted depth must be a 2-D H x W array");
  eval::Map2D<float> out{int(a.shape[0]), int(a.shape[1]), {}};
  out.values.assign(a.values.begin(), a.values.end());  // float32 in the file: exact
  return out;
}

}  // namespace longstream::cli
