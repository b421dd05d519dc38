#include "io/writers/preview_video.hpp"

#include <filesystem>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <stdexcept>

namespace longstream::io {

PreviewVideo::PreviewVideo(std::string path, double fps) : path_(std::move(path)), fps_(fps) {}

PreviewVideo::~PreviewVideo() = default;

void PreviewVideo::add(std::span<const uint8_t> rgb, int height, int width) {
  if (rgb.size() != size_t(height) * size_t(width) * 3) throw std::invalid_argument(path_ + ": frame has the wrong size");
  if (!writer_) {
    std::error_code ec;
    const auto folder = std::filesystem::path(path_).parent_path();
    if (!folder.empty()) std::filesystem::create_directories(folder, ec);
    if (ec) throw std::runtime_error("cannot create the folder of " + path_ + ": " + ec.message());
    writer_ = std::make_unique<cv::VideoWriter>(path_, cv::VideoWriter::fourcc('a', 'v', 'c', '1'), fps_,
                                                cv::Size(width, height));
    if (!writer_->isOpened())
      throw std::runtime_error("cannot write " + path_ + " (no H.264 encoder in OpenCV's video backend?); --no-videos skips it");
    height_ = height;
    width_ = width;
  }
  if (height != height_ || width != width_)
    throw std::invalid_argument(path_ + ": frame of " + std::to_string(width) + "x" + std::to_string(height) +
                                " after frames of " + std::to_string(width_) + "x" + std::to_string(height_));
  cv::Mat in(height, width, CV_8UC3, const_cast<uint8_t*>(rgb.data())), bgr;
  cv::cvtColor(in, bgr, cv::COLOR_RGB2BGR);
  writer_->write(bgr);
}

void PreviewVideo::close() {
  if (writer_) writer_->release();
  writer_.reset();
}

}  // namespace longstream::io
