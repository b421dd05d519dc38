#pragma once
// Writing small test images and videos with OpenCV for the frame-source tests.
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>
#include <stdexcept>
#include <string>

#include "engine/preprocess/rgb_image.hpp"

namespace longstream::cli::test_files {

// A w x h BGR image whose content encodes `tag`: every pixel is (tag, 255 - tag, x % 256)
// in RGB order, so a frame can be identified after resampling (R stays ~tag).
inline cv::Mat tagged_image(int w, int h, int tag) {
  cv::Mat m(h, w, CV_8UC3);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) m.at<cv::Vec3b>(y, x) = cv::Vec3b(static_cast<uint8_t>(x % 256), static_cast<uint8_t>(255 - tag), static_cast<uint8_t>(tag));
  return m;
}

inline void write_image(const std::string& path, const cv::Mat& m) {
  if (!cv::imwrite(path, m)) throw std::runtime_error("cannot write test image " + path);
}

inline void write_bytes(const std::string& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary) << bytes;
}

inline std::string read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// The R value at the image centre: the tag of a tagged image (resampling keeps flat
// channels exact).
inline int tag_of(const preprocess::RgbImage& img) { return img.at(img.width / 2, img.height / 2)[0]; }

// An MJPG .avi of `frames` tagged frames (tag = 20 * i) at `fps`.
inline void write_video(const std::string& path, int frames, double fps, int w = 96, int h = 64) {
  cv::VideoWriter writer(path, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), fps, cv::Size(w, h));
  if (!writer.isOpened()) throw std::runtime_error("cannot write test video " + path);
  for (int i = 0; i < frames; ++i) writer.write(tagged_image(w, h, 20 * i));
}

}  // namespace longstream::cli::test_files
