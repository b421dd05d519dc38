#pragma once
// An MP4 preview (images/rgb.mp4, depth/dpt_plasma.mp4) written frame by frame, as the
// official export makes them from its PNGs with ffmpeg: H.264 at 30 fps. Opened on the
// first frame; frames of another size are an error.
//
// No torn video under the final name: frames go to "<stem>.partial.mp4" (OpenCV's FFmpeg
// writer picks the container by the extension, so it stays .mp4), and close() checks
// that the closed file holds every frame before renaming it to `path` (OpenCV does not
// report write errors; a full disk shows as a file without its index).
//
// Checkpoints (docs/outputs.md, "Resuming a run"): save() closes the current segment,
// playable, as "<stem>.segment-NNN.mp4", and the next frame opens a new one; restore()
// drops the partial segment and any segment closed after that checkpoint, and close()
// joins the segments into `path` (decoded and encoded again: videos only need to play).
#include <cstdint>
#include <istream>
#include <memory>
#include <ostream>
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
  void close();  // a video that misses frames is a WriteFailed
  const std::string& path() const { return path_; }

  void save(std::ostream& state);
  void restore(std::istream& state);

 private:
  std::string partial_path() const;
  std::string segment_path(uint32_t segment) const;
  void close_segment(const std::string& to);  // releases the writer, then publish_partial
  void publish_partial(const std::string& to) const;  // checks the closed file's frames, renames it
  void join_segments();
  std::string path_;
  double fps_;
  int height_ = 0, width_ = 0;
  uint64_t frames_in_writer_ = 0;
  uint32_t segments_ = 0;  // closed segments (checkpoints)
  std::unique_ptr<cv::VideoWriter> writer_;
};

}  // namespace longstream::io
