#pragma once
// An MP4 preview (images/rgb.mp4, depth/dpt_plasma.mp4) written frame by frame, as the
// official export makes them from its PNGs with ffmpeg: H.264 at 30 fps. Opened on the
// first frame; frames of another size are an error.
#include <cstdint>
#include <memory>
#include <span>
#include <string>

namespace cv {
class VideoWriter;
}

namespace longstream::io {

class PreviewVideo {
 public:
  explicit PreviewVideo(std::string path, double fps = 30);
  ~PreviewVideo();
  PreviewVideo(const PreviewVideo&) = delete;
  PreviewVideo& operator=(const PreviewVideo&) = delete;

  // rgb: H x W x 3 RGB8.
  void add(std::span<const uint8_t> rgb, int height, int width);
  void close();
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  double fps_;
  int height_ = 0, width_ = 0;
  std::unique_ptr<cv::VideoWriter> writer_;
};

}  // namespace longstream::io
