#pragma once
// Frames for `longstream run`, decoded and preprocessed one at a time, never the whole
// sequence in memory.
//
//   FrameSourceOptions o;  o.stride = 2;  o.max_frames = 100;
//   auto source = prefetching(open_frame_source("scene/", o));   // folder or video file
//   while (auto frame = source->next()) use(frame->chw, frame->rgb);
//
// Image folders follow the official loader (spec section 2.1): *.png, else *.jpg, else
// *.jpeg in one folder, sorted by name; or the "generalizable" scene layout
// DIR/images/<camera>/ (first camera in sorted order unless one is named). Then every
// `stride`-th frame, at most `max_frames` of them. Errors (FrameSourceError) are one line
// naming the file; a corrupt frame stops the sequence (docs/preprocessing.md).
#include <chrono>
#include <cstddef>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "engine/preprocess/official_loader.hpp"

namespace longstream::io {

class FrameSourceError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct Frame {
  size_t index = 0;         // 0, 1, 2, ... in the produced sequence
  size_t source_index = 0;  // position in the sorted file list / frame number in the video
  std::string name;         // file stem, or "frame_NNNNNN" (video frame number)
  std::string source;       // image path, or the video path
  double timestamp = 0;     // seconds: the video frame's PTS; for images, source_index
                            // (live sources: the stream's PTS, else seconds since the first capture)
  // When the frame was captured (live sources) or read (files; `run` restamps it when it
  // takes the frame, since files are decoded ahead): the start of its latency.
  std::chrono::steady_clock::time_point captured_at{};
  double capture_unix_s = 0;  // the same moment as seconds since 1970 (for result lines)
  // Live sources that reconnected: how long the source was silent before this frame (the
  // gaps since the frame handed out before it, summed); unset without a reconnect.
  std::optional<double> gap_before_s;
  int source_width = 0;     // decoded (EXIF-oriented) size
  int source_height = 0;
  preprocess::RgbImage rgb;  // the final model input, 8-bit RGB (what --save-inputs writes)
  std::vector<float> chw;    // [3, H, W] floats in [0, 1], the model's input
};

struct FrameSourceOptions {
  int size = preprocess::kDefaultLongSide;  // long side before the snap to multiples of 14
  size_t stride = 1;                        // keep every stride-th frame (>= 1)
  size_t max_frames = 0;                    // 0: no limit
  std::string camera;                       // generalizable layout only: images/<camera>/
  size_t skip = 0;  // pass over the first `skip` frames (a resumed run did them); indices keep counting
};

// What a live source's capture thread saw (files: nullopt).
struct CaptureStats {
  size_t captured = 0;  // frames read from the source (before --stride)
  size_t dropped = 0;   // frames replaced by a newer one before the engine took them
};

class FrameSource {
 public:
  virtual ~FrameSource() = default;
  // The next frame, or nullopt at the end. Throws FrameSourceError.
  virtual std::optional<Frame> next() = 0;
  // How many frames next() will yield, when known in advance (for a video, the
  // container's frame count, which may be an estimate).
  virtual std::optional<size_t> frame_count() const = 0;
  // One line for logs and summary.json, e.g. "image folder scene/images/00 (120 frames)".
  virtual std::string description() const = 0;
  // A camera or network stream (io/sources/live_source.hpp) rather than files.
  virtual bool is_live() const { return false; }
  virtual std::optional<CaptureStats> capture_stats() const { return std::nullopt; }
  // Live sources that drop frames: when a newer frame than `frame` (the last one next()
  // gave) has arrived meanwhile, it replaces `frame` (same index; the old one counts as
  // dropped). `run` calls it after the session's start, which the first frame waited for.
  virtual void take_newer(Frame& frame) { (void)frame; }
};

// Now, as seconds since 1970 (capture times, gaps).
double unix_now();

// Stamps `f` with the current time as its capture time.
void stamp_capture_time(Frame& f);

// The preprocessing of every source: records the decoded size, applies the official
// resizes into f.rgb and the float conversion into f.chw. Throws FrameSourceError naming
// f.source.
void fill_preprocessed(Frame& f, const preprocess::RgbImage& decoded, int size);

// The folder whose images form the sequence: `input` itself, or the camera folder of
// the generalizable layout (input/images/<camera>/). Throws FrameSourceError.
std::string resolve_image_dir(const std::string& input, const std::string& camera = "");

// The sorted file list the official loader would read from `dir`: *.png, else *.jpg,
// else *.jpeg (hidden files excluded); failing all of those, the first image of each
// sub-folder (the official nested rule); failing that, the same extensions in any
// letter case (an extension: the official loader would find nothing). No stride applied.
std::vector<std::string> list_image_files(const std::string& dir);

// Decodes + preprocesses one image: the loader geometry, both resizes, the float
// conversion. Throws FrameSourceError naming `path`.
Frame load_image_frame(const std::string& path, int size);

std::unique_ptr<FrameSource> open_image_files(std::vector<std::string> files, const FrameSourceOptions& options,
                                              std::string label);
std::unique_ptr<FrameSource> open_image_folder(const std::string& input, const FrameSourceOptions& options);
std::unique_ptr<FrameSource> open_video(const std::string& path, const FrameSourceOptions& options);
// A folder -> open_image_folder; a .png/.jpg/.jpeg file -> that single image; any other
// file -> open_video.
std::unique_ptr<FrameSource> open_frame_source(const std::string& input, const FrameSourceOptions& options);

// Wraps `inner` so that the next frames are decoded and preprocessed on a background
// thread while the caller works: at most `depth` ready frames are queued (plus the one
// being produced). Errors surface from next() in sequence order.
std::unique_ptr<FrameSource> prefetching(std::unique_ptr<FrameSource> inner, size_t depth = 2);

}  // namespace longstream::io
