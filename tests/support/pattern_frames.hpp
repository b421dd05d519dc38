#pragma once
// An image folder for end-to-end runs: frames of a smooth moving pattern, img_000.png ...,
// at the tiny model's 70 x 56 input by default (so --size 70 leaves them unresampled);
// `fx`, `fy` are the pattern's spatial frequencies.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>

#include <opencv2/imgcodecs.hpp>

namespace longstream::testing {

inline void write_frames(const std::string& dir, int n, int w = 70, int h = 56, double fx = 0.2, double fy = 0.15) {
  std::filesystem::create_directories(dir);
  for (int f = 0; f < n; ++f) {
    cv::Mat img(h, w, CV_8UC3);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x)
        img.at<cv::Vec3b>(y, x) = cv::Vec3b(uint8_t(128 + 100 * std::sin(fx * x + 0.3 * f)),
                                            uint8_t(128 + 90 * std::cos(fy * y - 0.2 * f)),
                                            uint8_t((x * 3 + y * 2 + f * 7) % 256));
    char name[32];
    std::snprintf(name, sizeof name, "img_%03d.png", f);
    cv::imwrite(dir + "/" + name, img);
  }
}

}  // namespace longstream::testing
