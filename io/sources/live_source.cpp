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

Clock::duration seconds(double s) { return std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(s)); }

std::string seconds_text(double s) {
  char text[64];
  std::snprintf(text, sizeof text, "%g", s);
  return text;
}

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
  size_t connection = 0;   // which opening of the source delivered it (0: the first)
  double gap_total_s = 0;  // Shared::closed_gap_s when it arrived
};

// Opens (or reopens) the source into `cap`: "" or why it cannot.
using Opener = std::function<std::string(cv::VideoCapture& cap)>;

// What the capture thread and the consumer share; owned jointly so that a capture thread
// still blocked in a read when the source is destroyed can be left to finish on its own.
struct Shared {
  cv::VideoCapture cap;
  std::mutex mutex;
  std::condition_variable cv;
  std::deque<RawFrame> frames;
  CaptureStats stats;
  Clock::time_point last_arrival = Clock::now();
  double last_arrival_unix = unix_now();
  bool ended = false, stalled = false, stop = false, exited = false;
  std::string end_reason;
  // Reconnecting (LiveSourceOptions::reconnect): the gaps, the last one open while it
  // has not resumed; the attempt under way (0: none); the resumed gaps' time, summed.
  std::vector<SourceGap> gaps;
  Clock::time_point gap_started;
  size_t attempt = 0, connection = 0;
  double closed_gap_s = 0;
};

bool in_gap(const Shared& s) { return !s.gaps.empty() && !s.gaps.back().resumed; }

// The capture thread after the source stopped delivering: reopens it with backoff until
// it opens (true) or the capture must end (false: stopped, or stalled with the state set).
bool reconnect(Shared& s, const LiveSourceOptions& o, const std::string& cause, const Opener& reopen) {
  s.cap.release();
  std::unique_lock<std::mutex> lock(s.mutex);
  if (!in_gap(s)) {  // a reopened source that failed again before a frame: the same gap
    s.gaps.push_back({s.last_arrival_unix, 0, cause, 0, false});
    s.gap_started = s.last_arrival;
  }
  const bool stalls = o.stall_timeout_s > 0;
  const Clock::time_point stall_at = s.last_arrival + seconds(o.stall_timeout_s);
  for (;;) {
    SourceGap& gap = s.gaps.back();
    Clock::time_point wake = Clock::now() + seconds(reconnect_backoff_s(gap.attempts + 1, o));
    if (stalls) wake = std::min(wake, stall_at);
    s.cv.wait_until(lock, wake, [&] { return s.stop; });
    if (s.stop) return false;
    if (stalls && Clock::now() >= stall_at) {
      s.ended = s.stalled = true;
      s.end_reason = gap.cause;
      return false;
    }
    s.attempt = ++gap.attempts;
    s.cv.notify_all();  // next() reports the attempt
    lock.unlock();
    const bool opened = reopen(s.cap).empty();
    lock.lock();
    if (opened) {
      ++s.connection;
      return true;
    }
  }
}

void capture_loop(const std::shared_ptr<Shared>& s, LiveSourceOptions o, Opener reopen) {
  for (size_t number = 0;;) {  // `number`: the next captured frame's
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
    if (!ok && o.reconnect) {
      // The back end's read timeout is --reconnect-after: a read that failed after that
      // long a silence is a silent source, not its end.
      const double silent = std::chrono::duration<double>(Clock::now() - s->last_arrival).count();
      std::string cause = error;
      if (cause.empty())
        cause = silent >= 0.9 * o.reconnect_after_s ? "no frame for " + seconds_text(o.reconnect_after_s) + " s"
                                                    : "the stream ended";
      lock.unlock();
      if (!reconnect(*s, o, cause, reopen)) break;
      continue;
    }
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
    s->last_arrival_unix = raw.capture_unix_s = unix_now();
    if (in_gap(*s)) {  // the first frame after a reconnect closes the gap
      SourceGap& gap = s->gaps.back();
      gap.resumed = true;
      gap.duration_s = std::chrono::duration<double>(raw.captured_at - s->gap_started).count();
      s->closed_gap_s += gap.duration_s;
      s->attempt = 0;
    }
    raw.connection = s->connection;
    raw.gap_total_s = s->closed_gap_s;
    raw.number = number++;
    raw.pts_ms = s->cap.get(cv::CAP_PROP_POS_MSEC);
    if (raw.number % o.stride != 0) continue;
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
  LiveSource(std::string input, std::string kind, std::shared_ptr<Shared> shared, const LiveSourceOptions& o,
             Opener reopen)
      : input_(std::move(input)), kind_(std::move(kind)), options_(o), shared_(std::move(shared)) {
    thread_ = std::thread(capture_loop, shared_, options_, std::move(reopen));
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
          const size_t attempts = in_gap(*shared_) ? shared_->gaps.back().attempts : 0;
          throw LiveSourceStalled(input_ + ": no frame for " + seconds_text(options_.stall_timeout_s) +
                                  " s, stopping (--stall-timeout" +
                                  (options_.reconnect ? "; " + std::to_string(attempts) + " reconnect attempts" : "") +
                                  ")");
        }
        if (shared_->attempt != reported_attempt_) {
          reported_attempt_ = shared_->attempt;
          if (on_attempt_ && reported_attempt_ > 0) {
            lock.unlock();
            on_attempt_(reported_attempt_);
            lock.lock();
            continue;
          }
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
      pts_offset_s_ = 0;
    }
    const std::optional<double> gap = frame.gap_before_s;  // the replaced frame's gap is this one's
    frame = make_frame(std::move(raw), frame.index);
    if (gap) frame.gap_before_s = *gap + frame.gap_before_s.value_or(0);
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
  std::vector<SourceGap> gaps() const {
    std::lock_guard<std::mutex> lock(shared_->mutex);
    std::vector<SourceGap> gaps = shared_->gaps;
    if (in_gap(*shared_)) gaps.back().duration_s = std::chrono::duration<double>(Clock::now() - shared_->gap_started).count();
    return gaps;
  }
  void on_attempt(std::function<void(size_t)> callback) { on_attempt_ = std::move(callback); }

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
    if (raw.gap_total_s > handed_gap_s_) {
      f.gap_before_s = raw.gap_total_s - handed_gap_s_;
      handed_gap_s_ = raw.gap_total_s;
    }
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
  // A reopened stream's PTS start again: they go on from the last frame's, plus the
  // capture time between the two frames.
  double timestamp_seconds(const RawFrame& raw, size_t index) {
    if (index > 0 && raw.connection != last_connection_ && use_pts_ && std::isfinite(raw.pts_ms))
      pts_offset_s_ = last_pts_s_ + std::chrono::duration<double>(raw.captured_at - last_captured_at_).count() -
                      raw.pts_ms / 1000.0;
    last_connection_ = raw.connection;
    last_captured_at_ = raw.captured_at;
    double t = raw.pts_ms / 1000.0 + pts_offset_s_;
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
  double last_pts_s_ = -1, pts_offset_s_ = 0;
  size_t last_connection_ = 0;
  Clock::time_point first_capture_, last_captured_at_;
  double handed_gap_s_ = 0;  // Shared::closed_gap_s of the last frame handed out
  size_t reported_attempt_ = 0;
  std::function<void(size_t)> on_attempt_;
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

double reconnect_backoff_s(size_t attempt, const LiveSourceOptions& o) {
  double wait = o.backoff_first_s;
  for (size_t i = 1; i < attempt && wait < o.backoff_max_s; ++i) wait *= 2;
  return std::min(wait, o.backoff_max_s);
}

namespace {

// The back ends' timeouts as VideoCapture open parameters (FFmpeg only; 0: its defaults).
std::vector<int> timeout_params(double open_s, double read_s) {
  std::vector<int> params;
  auto add = [&](int key, double s) {
    if (s <= 0) return;
    params.push_back(key);
    params.push_back(int(std::min(s, 3600.0) * 1000));
  };
  add(cv::CAP_PROP_OPEN_TIMEOUT_MSEC, open_s);
  add(cv::CAP_PROP_READ_TIMEOUT_MSEC, read_s);
  return params;
}

// Opens `input` into `cap`: "" or the reason it cannot (after the input's name).
std::string open_capture(cv::VideoCapture& cap, const std::string& input, const std::vector<int>& params) {
  QuietOpenCvLog quiet;
  if (is_camera_index(input) || is_camera_device(input)) {
    std::error_code ec;
    if (is_camera_device(input) && !std::filesystem::exists(input, ec)) return "no such camera device";
    const int api = cv::videoio_registry::hasBackend(cv::CAP_V4L2) ? cv::CAP_V4L2 : cv::CAP_ANY;
    try {
      if (is_camera_index(input)) cap.open(std::stoi(input), api);
      else cap.open(input, api);
    } catch (const cv::Exception& e) {
      return "cannot open camera (" + e.err + ")";
    }
    return cap.isOpened() ? "" : "cannot open camera (no such device, busy, or no permission)";
  }
  try {
    cap.open(input, cv::CAP_FFMPEG, params);
  } catch (const cv::Exception& e) {
    return "cannot open stream (" + e.err + ")";
  }
  return cap.isOpened() ? "" : "cannot open stream (unreachable, refused, timed out or not a video stream)";
}

}  // namespace

std::unique_ptr<FrameSource> open_live_source(const std::string& input, const LiveSourceOptions& o) {
  if (o.stride < 1) throw FrameSourceError("--stride must be at least 1");
  if (o.size < preprocess::kPatchSize)
    throw FrameSourceError("--size must be at least " + std::to_string(preprocess::kPatchSize));
  if (!(o.stall_timeout_s >= 0)) throw FrameSourceError("--stall-timeout must be >= 0");
  if (o.reconnect && !(o.reconnect_after_s > 0)) throw FrameSourceError("--reconnect-after must be > 0");
  if (o.reconnect && !(o.backoff_first_s > 0 && o.backoff_max_s >= o.backoff_first_s))
    throw FrameSourceError("the reconnect backoff must be > 0 and its maximum at least its first wait");
  // FFmpeg's own log lines (connection refused, overreads of a cut frame) would come on
  // top of our one line; OPENCV_FFMPEG_LOGLEVEL set by the user wins.
  setenv("OPENCV_FFMPEG_LOGLEVEL", "-8", 0);
  const bool camera = is_camera_index(input) || is_camera_device(input);
  if (!camera && !cv::videoio_registry::hasBackend(cv::CAP_FFMPEG))
    throw FrameSourceError(input + ": cannot open network streams: this OpenCV has no FFmpeg back end");
  // The back ends' own open/read timeouts follow --stall-timeout (their defaults are 30 s);
  // reconnecting, a read gives up after --reconnect-after. An open (a reopen too) ends as
  // soon as the source answers; next() reports the stall on time whatever it waits for.
  const std::vector<int> params =
      timeout_params(o.stall_timeout_s, o.reconnect ? o.reconnect_after_s : o.stall_timeout_s);
  auto shared = std::make_shared<Shared>();
  if (std::string why = open_capture(shared->cap, input, params); !why.empty())
    throw FrameSourceError(input + ": " + why);
  Opener reopen = [input, params](cv::VideoCapture& cap) { return open_capture(cap, input, params); };
  return std::make_unique<LiveSource>(input, camera ? "camera" : "stream", std::move(shared), o, std::move(reopen));
}

std::string end_reason(const FrameSource& source) {
  const auto* live = dynamic_cast<const LiveSource*>(&source);
  return live ? live->end_reason() : "";
}

std::vector<SourceGap> source_gaps(const FrameSource& source) {
  const auto* live = dynamic_cast<const LiveSource*>(&source);
  return live ? live->gaps() : std::vector<SourceGap>{};
}

void on_reconnect_attempt(FrameSource& source, std::function<void(size_t attempt)> callback) {
  if (auto* live = dynamic_cast<LiveSource*>(&source)) live->on_attempt(std::move(callback));
}

}  // namespace longstream::io
