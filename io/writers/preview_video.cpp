#include "io/writers/preview_video.hpp"

#include <cstdio>
#include <filesystem>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <stdexcept>

#include "io/formats/file_write.hpp"
#include "io/formats/writer_state.hpp"

namespace longstream::io {

namespace fs = std::filesystem;

namespace {

std::string with_suffix(const std::string& path, const std::string& suffix) {
  const fs::path p(path);
  return (p.parent_path() / (p.stem().string() + suffix + p.extension().string())).string();
}

void rename_or_throw(const std::string& from, const std::string& to) {
  std::error_code ec;
  fs::rename(from, to, ec);
  if (ec) throw WriteFailed(to, ec.message());
}

}  // namespace

PreviewVideo::PreviewVideo(std::string path, double fps) : path_(std::move(path)), fps_(fps) {}

PreviewVideo::~PreviewVideo() = default;

std::string PreviewVideo::partial_path() const { return with_suffix(path_, ".partial"); }

std::string PreviewVideo::segment_path(uint32_t segment) const {
  char suffix[32];
  std::snprintf(suffix, sizeof suffix, ".segment-%03u", segment);
  return with_suffix(path_, suffix);
}

void PreviewVideo::add(std::span<const uint8_t> rgb, int height, int width) {
  if (rgb.size() != size_t(height) * size_t(width) * 3) throw std::invalid_argument(path_ + ": frame has the wrong size");
  if (height_ && (height != height_ || width != width_))
    throw std::invalid_argument(path_ + ": frame of " + std::to_string(width) + "x" + std::to_string(height) +
                                " after frames of " + std::to_string(width_) + "x" + std::to_string(height_));
  if (!writer_) {
    std::error_code ec;
    const auto folder = fs::path(path_).parent_path();
    if (!folder.empty()) fs::create_directories(folder, ec);
    if (ec) throw WriteFailed(folder.string(), ec.message());
    writer_ = std::make_unique<cv::VideoWriter>(partial_path(), cv::VideoWriter::fourcc('a', 'v', 'c', '1'), fps_,
                                                cv::Size(width, height));
    if (!writer_->isOpened())
      throw std::runtime_error("cannot write " + path_ + " (no H.264 encoder in OpenCV's video backend?); --no-videos skips it");
    height_ = height;
    width_ = width;
    frames_in_writer_ = 0;
  }
  cv::Mat in(height, width, CV_8UC3, const_cast<uint8_t*>(rgb.data())), bgr;
  cv::cvtColor(in, bgr, cv::COLOR_RGB2BGR);
  writer_->write(bgr);
  ++frames_in_writer_;
}

void PreviewVideo::close_segment(const std::string& to) {
  writer_->release();
  writer_.reset();
  publish_partial(to);
}

void PreviewVideo::publish_partial(const std::string& to) const {
  // Closed: the index is written last, so a file that reads back with every frame is whole.
  const cv::VideoCapture check(partial_path());
  if (!check.isOpened() || uint64_t(check.get(cv::CAP_PROP_FRAME_COUNT)) != frames_in_writer_)
    throw WriteFailed(path_, "the video is incomplete (a full disk?)");
  rename_or_throw(partial_path(), to);
  sync_parent_folder(to);
}

void PreviewVideo::join_segments() {
  cv::VideoWriter out(partial_path(), cv::VideoWriter::fourcc('a', 'v', 'c', '1'), fps_, cv::Size(width_, height_));
  if (!out.isOpened()) throw std::runtime_error("cannot write " + path_ + " (no H.264 encoder in OpenCV's video backend?)");
  frames_in_writer_ = 0;
  for (uint32_t s = 0; s < segments_; ++s) {
    cv::VideoCapture in(segment_path(s));
    if (!in.isOpened()) throw std::runtime_error("cannot read " + segment_path(s) + " to join it into " + path_);
    for (cv::Mat frame; in.read(frame); ++frames_in_writer_) out.write(frame);
  }
  out.release();
  publish_partial(path_);
  for (uint32_t s = 0; s < segments_; ++s) {
    std::error_code ec;
    fs::remove(segment_path(s), ec);
  }
  segments_ = 0;
}

void PreviewVideo::close() {
  if (segments_ == 0) {
    if (writer_) close_segment(path_);
    return;
  }
  if (writer_) close_segment(segment_path(segments_++));
  join_segments();
}

void PreviewVideo::save(std::ostream& state) {
  if (writer_) close_segment(segment_path(segments_++));
  StateOut out(state);
  out.tag("VIDE");
  out.put<uint32_t>(segments_);
  out.put<int32_t>(height_);
  out.put<int32_t>(width_);
}

void PreviewVideo::restore(std::istream& state) {
  StateIn in(state);
  in.tag("VIDE");
  segments_ = in.get<uint32_t>();
  height_ = in.get<int32_t>();
  width_ = in.get<int32_t>();
  for (uint32_t s = 0; s < segments_; ++s)
    if (!fs::exists(segment_path(s))) throw std::runtime_error("cannot resume: " + segment_path(s) + " is missing");
  // What the killed run wrote after the checkpoint: its frames come again.
  std::error_code ec;
  fs::remove(partial_path(), ec);
  for (uint32_t s = segments_; fs::exists(segment_path(s), ec); ++s) fs::remove(segment_path(s), ec);
}

}  // namespace longstream::io
