#include "io/sources/live_source.hpp"

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <cmath>
#include <condition_variable>
#include <deque>
#include <filesystem>
#include <mutex>
#include <opencv2/core/utils/logger.hpp>
#include <opencv2/videoio.hpp>
#include <opencv2/videoio/registry.hpp>
#include <thread>

#include "io/sources/image_decode.hpp"

namespace longstream::io {

namespace {

using Clock = std::chrono::steady_clock;

const char* const kStreamSchemes[] = {"rtsp", "rtsps", "rtmp", "http", "https", "udp", "tcp", "rtp", "srt"};

std::string url_scheme(const std::string& s) {
  const size_t colon = s.find("://");
  if (colon == std::string::npos || colon == 0) return "";
  std::string scheme = s.substr(0, colon);
  for (char& c : scheme) c = char(std::tolower(static_cast<unsigned char>(c)));
  return scheme;
}

bool is_camera_index(const std::string& s) {
  return !s.empty() && s.size() <= 4 && std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; });
}

bool is_camera_device(const std::string& s) { return s.rfind("/dev/video", 0) == 0; }

// OpenCV's own warnings while a source opens ("can't open camera by index") would come on
// top of our one error line.
class QuietOpenCvLog {
 public:
  QuietOpenCvLog() : old_(cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_ERROR)) {}
  ~QuietOpenCvLog() { cv::utils::logging::setLogLevel(old_); }
  QuietOpenCvLog(const QuietOpenCvLog&) = delete;
  QuietOpenCvLog& operator=(const QuietOpenCvLog&) = delete;

 private:
  cv::utils::logging::LogLevel old_;
};

struct RawFrame {
  cv::Mat bgr;
  size_t number = 0;  // capture order, before stride
  double pts_ms = -1;
  Clock::time_point captured_at;
  double capture_unix_s = 0;
};

// What the capture thread and the consumer share; owned jointly so that a capture thread
// still blocked in a read when the source is destroyed can be left to finish on its own.
struct Shared {
  cv::VideoCapture cap;
  std::mutex mutex;
  std::condition_variable cv;
  std::deque<RawFrame> frames;
  CaptureStats stats;
  Clock::time_point last_arrival = Clock::now();
  bool ended = false, stalled = false, stop = false, exited = false;
  std::string end_reason;
};

void capture_loop(const std::shared_ptr<Shared>& s, LiveSourceOptions o) {
  for (size_t number = 0;; ++number) {
    {
      std::lock_guard<std::mutex> lock(s->mutex);
      if (s->stop) break;
    }
    RawFrame raw;
    bool ok = false;
    std::string error;
    try {
      ok = s->cap.read(raw.bgr) && !raw.bgr.empty();
    } catch (const cv::Exception& e) {
      error = "read error (" + e.err + ")";
    }
    std::unique_lock<std::mutex> lock(s->mutex);
    if (!ok) {
      s->ended = true;
      s->end_reason = error.empty() ? "the stream ended" : error;
      // The back end's read timeout is --stall-timeout: a read that failed after that
      // long a silence is the stall, not the end.
      const double silent = std::chrono::duration<double>(Clock::now() - s->last_arrival).count();
      s->stalled = o.stall_timeout_s > 0 && silent >= 0.9 * o.stall_timeout_s;
      break;
    }
    ++s->stats.captured;
    s->last_arrival = raw.captured_at = Clock::now();
    raw.capture_unix_s =
        std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
    raw.number = number;
    raw.pts_ms = s->cap.get(cv::CAP_PROP_POS_MSEC);
    if (number % o.stride != 0) continue;
    if (o.drop) {
      s->stats.dropped += s->frames.size();
      s->frames.clear();
    } else {
      s->cv.wait(lock, [&] { return s->frames.size() < o.queue_frames || s->stop; });
      if (s->stop) break;
    }
    s->frames.push_back(std::move(raw));
    s->cv.notify_all();
  }
  std::lock_guard<std::mutex> lock(s->mutex);
  s->exited = true;
  s->cv.notify_all();
}

class LiveSource final : public FrameSource {
 public:
  LiveSource(std::string input, std::string kind, std::shared_ptr<Shared> shared, const LiveSourceOptions& o)
      : input_(std::move(input)), kind_(std::move(kind)), options_(o), shared_(std::move(shared)) {
    thread_ = std::thread(capture_loop, shared_, options_);
  }

  ~LiveSource() override {
    std::unique_lock<std::mutex> lock(shared_->mutex);
    shared_->stop = true;
    shared_->cv.notify_all();
    // A read blocked on a silent stream returns at the back end's read timeout; do not
    // hold the exit for it.
    if (shared_->cv.wait_for(lock, std::chrono::seconds(2), [&] { return shared_->exited; })) {
      lock.unlock();
      thread_.join();
    } else {
      lock.unlock();
      thread_.detach();
    }
  }

  std::optional<Frame> next() override {
    if (options_.max_frames && produced_ >= options_.max_frames) return std::nullopt;
    RawFrame raw;
    {
      std::unique_lock<std::mutex> lock(shared_->mutex);
      for (;;) {
        if (!shared_->frames.empty()) {
          raw = std::move(shared_->frames.front());
          shared_->frames.pop_front();
          shared_->cv.notify_all();
          break;
        }
        if (options_.stop_requested && options_.stop_requested()) return std::nullopt;
        const double silent = std::chrono::duration<double>(Clock::now() - shared_->last_arrival).count();
        if (shared_->ended && !shared_->stalled) return std::nullopt;
        if (shared_->stalled || (options_.stall_timeout_s > 0 && silent >= options_.stall_timeout_s)) {
          char text[64];
          std::snprintf(text, sizeof text, "%g", options_.stall_timeout_s);
          throw LiveSourceStalled(input_ + ": no frame for " + text + " s, stopping (--stall-timeout)");
        }
        shared_->cv.wait_for(lock, std::chrono::milliseconds(50));
      }
    }
    Frame f = make_frame(std::move(raw), produced_);
    ++produced_;
    return f;
  }

  void take_newer(Frame& frame) override {
    if (!options_.drop) return;
    RawFrame raw;
    {
      std::lock_guard<std::mutex> lock(shared_->mutex);
      if (shared_->frames.empty()) return;
      raw = std::move(shared_->frames.front());
      shared_->frames.pop_front();
      ++shared_->stats.dropped;  // `frame`, never processed
    }
    if (frame.index == 0) {  // the timestamps restart from the new first frame
      use_pts_ = true;
      last_pts_s_ = -1;
    }
    frame = make_frame(std::move(raw), frame.index);
  }

  std::optional<size_t> frame_count() const override { return std::nullopt; }
  // (No frame rate: what network back ends report is often a guess.)
  std::string description() const override { return kind_ + " " + input_; }
  bool is_live() const override { return true; }
  std::optional<CaptureStats> capture_stats() const override {
    std::lock_guard<std::mutex> lock(shared_->mutex);
    return shared_->stats;
  }
  std::string end_reason() const {
    std::lock_guard<std::mutex> lock(shared_->mutex);
    return shared_->ended ? shared_->end_reason : "";
  }

 private:
  Frame make_frame(RawFrame&& raw, size_t index) {
    Frame f;
    f.index = index;
    f.source_index = raw.number;
    char name[32];
    std::snprintf(name, sizeof name, "frame_%06zu", raw.number);
    f.name = name;
    f.source = input_;
    f.captured_at = raw.captured_at;
    f.capture_unix_s = raw.capture_unix_s;
    if (index == 0) first_capture_ = raw.captured_at;
    f.timestamp = timestamp_seconds(raw, index);
    try {
      fill_preprocessed(f, rgb_from_mat(raw.bgr, input_ + " frame " + std::to_string(raw.number)), options_.size);
    } catch (const ImageDecodeError& e) {
      throw FrameSourceError(e.what());
    }
    if (width_ == 0) {
      width_ = f.rgb.width;
      height_ = f.rgb.height;
    } else if (f.rgb.width != width_ || f.rgb.height != height_) {
      throw FrameSourceError(input_ + ": the stream changed its frame size to " + std::to_string(f.source_width) +
                             "x" + std::to_string(f.source_height) + " at frame " + std::to_string(raw.number));
    }
    return f;
  }

  // The stream's PTS where its back end reports increasing ones, else the capture clock.
  double timestamp_seconds(const RawFrame& raw, size_t index) {
    double t = raw.pts_ms / 1000.0;
    const bool usable = use_pts_ && std::isfinite(raw.pts_ms) && raw.pts_ms >= 0 && (index == 0 || t > last_pts_s_);
    if (!usable) {
      use_pts_ = false;  // once unreliable, one clock for the whole run
      t = std::chrono::duration<double>(raw.captured_at - first_capture_).count();
    }
    last_pts_s_ = t;
    return t;
  }

  std::string input_, kind_;
  LiveSourceOptions options_;
  std::shared_ptr<Shared> shared_;
  size_t produced_ = 0;
  int width_ = 0, height_ = 0;
  bool use_pts_ = true;
  double last_pts_s_ = -1;
  Clock::time_point first_capture_;
  std::thread thread_;
};

}  // namespace

bool is_live_input(const std::string& input) {
  if (is_camera_index(input) || is_camera_device(input)) {
    std::error_code ec;
    // A file or folder of that name wins (an image folder called "0").
    return !(is_camera_index(input) && std::filesystem::exists(input, ec));
  }
  const std::string scheme = url_scheme(input);
  return std::any_of(std::begin(kStreamSchemes), std::end(kStreamSchemes), [&](const char* s) { return scheme == s; });
}

std::unique_ptr<FrameSource> open_live_source(const std::string& input, const LiveSourceOptions& o) {
  if (o.stride < 1) throw FrameSourceError("--stride must be at least 1");
  if (o.size < preprocess::kPatchSize)
    throw FrameSourceError("--size must be at least " + std::to_string(preprocess::kPatchSize));
  if (!(o.stall_timeout_s >= 0)) throw FrameSourceError("--stall-timeout must be >= 0");
  // FFmpeg's own log lines (connection refused, overreads of a cut frame) would come on
  // top of our one line; OPENCV_FFMPEG_LOGLEVEL set by the user wins.
  setenv("OPENCV_FFMPEG_LOGLEVEL", "-8", 0);
  auto shared = std::make_shared<Shared>();
  // The back ends' own open/read timeouts follow --stall-timeout (their defaults are 30 s).
  const int timeout_ms = o.stall_timeout_s > 0 ? int(std::min(o.stall_timeout_s, 3600.0) * 1000) : 0;
  std::vector<int> params;
  if (timeout_ms > 0) params = {cv::CAP_PROP_OPEN_TIMEOUT_MSEC, timeout_ms, cv::CAP_PROP_READ_TIMEOUT_MSEC, timeout_ms};
  std::string kind;
  QuietOpenCvLog quiet;
  if (is_camera_index(input) || is_camera_device(input)) {
    kind = "camera";
    std::error_code ec;
    if (is_camera_device(input) && !std::filesystem::exists(input, ec))
      throw FrameSourceError(input + ": no such camera device");
    const int api = cv::videoio_registry::hasBackend(cv::CAP_V4L2) ? cv::CAP_V4L2 : cv::CAP_ANY;
    try {
      if (is_camera_index(input)) shared->cap.open(std::stoi(input), api);
      else shared->cap.open(input, api);
    } catch (const cv::Exception& e) {
      throw FrameSourceError(input + ": cannot open camera (" + e.err + ")");
    }
    if (!shared->cap.isOpened())
      throw FrameSourceError(input + ": cannot open camera (no such device, busy, or no permission)");
  } else {
    kind = "stream";
    if (!cv::videoio_registry::hasBackend(cv::CAP_FFMPEG))
      throw FrameSourceError(input + ": cannot open network streams: this OpenCV has no FFmpeg back end");
    try {
      shared->cap.open(input, cv::CAP_FFMPEG, params);
    } catch (const cv::Exception& e) {
      throw FrameSourceError(input + ": cannot open stream (" + e.err + ")");
    }
    if (!shared->cap.isOpened())
      throw FrameSourceError(input + ": cannot open stream (unreachable, refused, timed out or not a video stream)");
  }
  return std::make_unique<LiveSource>(input, kind, std::move(shared), o);
}

std::string end_reason(const FrameSource& source) {
  const auto* live = dynamic_cast<const LiveSource*>(&source);
  return live ? live->end_reason() : "";
}

}  // namespace longstream::io
