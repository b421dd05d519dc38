#include "io/sources/frame_source.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <deque>
#include <exception>
#include <filesystem>
#include <mutex>
#include <opencv2/videoio.hpp>
#include <opencv2/videoio/registry.hpp>
#include <thread>

#include "io/sources/image_decode.hpp"

namespace longstream::io {

namespace fs = std::filesystem;

namespace {

// The official loader's extensions, in priority order.
const char* const kExtensions[] = {".png", ".jpg", ".jpeg"};

std::string size_text(int w, int h) { return std::to_string(w) + "x" + std::to_string(h); }

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

bool is_image_name(const std::string& name) {
  const std::string l = lower(name);
  return std::any_of(std::begin(kExtensions), std::end(kExtensions), [&](const char* e) { return ends_with(l, e); });
}

bool is_dir(const fs::path& p) {
  std::error_code ec;
  return fs::is_directory(p, ec);
}

// Regular files (links followed) of `dir` whose name ends in `ext`, not hidden (Python's
// glob skips dot files), sorted by name as Python sorts strings (code point order).
std::vector<std::string> files_with_extension(const fs::path& dir, const std::string& ext, bool any_case) {
  std::vector<std::string> names;
  std::error_code ec;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.empty() || name[0] == '.') continue;
    if (!(any_case ? ends_with(lower(name), ext) : ends_with(name, ext))) continue;
    std::error_code fec;
    if (!fs::is_regular_file(it->path(), fec)) continue;
    names.push_back(name);
  }
  if (ec) throw FrameSourceError("cannot list folder " + dir.string() + ": " + ec.message());
  std::sort(names.begin(), names.end());
  std::vector<std::string> paths;
  for (const auto& n : names) paths.push_back((dir / n).string());
  return paths;
}

std::vector<std::string> direct_image_files(const fs::path& dir, bool any_case = false) {
  for (const char* ext : kExtensions) {
    auto files = files_with_extension(dir, ext, any_case);
    if (!files.empty()) return files;
  }
  return {};
}

std::vector<std::string> sorted_subdirs(const fs::path& dir) {
  std::vector<std::string> names;
  std::error_code ec;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.empty() || name[0] == '.') continue;
    if (is_dir(it->path())) names.push_back(name);
  }
  if (ec) throw FrameSourceError("cannot list folder " + dir.string() + ": " + ec.message());
  std::sort(names.begin(), names.end());
  return names;
}

std::string join_names(const std::vector<std::string>& names) {
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : ", ") + n;
  return out.empty() ? "none" : out;
}

void check_options(const FrameSourceOptions& o) {
  if (o.stride < 1) throw FrameSourceError("--stride must be at least 1");
  if (o.size < preprocess::kPatchSize)
    throw FrameSourceError("--size must be at least " + std::to_string(preprocess::kPatchSize));
}

// Every frame of a sequence must preprocess to the first frame's size (the official
// loader stacks them into one tensor).
class SizeGuard {
 public:
  void check(const Frame& f) {
    if (!first_name_) {
      first_name_ = f.name;
      width_ = f.rgb.width;
      height_ = f.rgb.height;
      return;
    }
    if (f.rgb.width != width_ || f.rgb.height != height_)
      throw FrameSourceError(f.source + ": preprocesses to " + size_text(f.rgb.width, f.rgb.height) +
                             " (from " + size_text(f.source_width, f.source_height) + ") but the first frame '" +
                             *first_name_ + "' gave " + size_text(width_, height_) +
                             "; all frames of a sequence must have one size");
  }

 private:
  std::optional<std::string> first_name_;
  int width_ = 0, height_ = 0;
};

class ImageFileSource final : public FrameSource {
 public:
  struct Entry {
    std::string path;
    size_t source_index;  // position in the file list before stride
  };

  ImageFileSource(std::vector<Entry> entries, int size, std::string label, size_t skip)
      : files_(std::move(entries)), size_(size), label_(std::move(label)), pos_(skip) {}

  std::optional<Frame> next() override {
    if (pos_ >= files_.size()) return std::nullopt;
    Frame f = load_image_frame(files_[pos_].path, size_);
    f.index = pos_;
    f.source_index = files_[pos_].source_index;
    f.timestamp = static_cast<double>(f.source_index);
    guard_.check(f);
    stamp_capture_time(f);
    ++pos_;
    return f;
  }
  std::optional<size_t> frame_count() const override { return files_.size(); }
  std::string description() const override { return label_ + " (" + std::to_string(files_.size()) + " frames)"; }

 private:
  std::vector<Entry> files_;
  int size_;
  std::string label_;
  size_t pos_ = 0;
  SizeGuard guard_;
};

class VideoSource final : public FrameSource {
 public:
  VideoSource(const std::string& path, const FrameSourceOptions& o) : path_(path), options_(o) {
    // FFmpeg only, where OpenCV has it: it reads nearly everything, and the other
    // backends (GStreamer, image sequences) print noise for files they cannot open.
    if (cv::videoio_registry::hasBackend(cv::CAP_FFMPEG))
      cap_.open(path, cv::CAP_FFMPEG);
    else
      cap_.open(path, cv::CAP_ANY);
    if (!cap_.isOpened()) throw FrameSourceError(path + ": cannot open video (unreadable file or unsupported format)");
    fps_ = cap_.get(cv::CAP_PROP_FPS);
    const double n = cap_.get(cv::CAP_PROP_FRAME_COUNT);
    if (std::isfinite(n) && n > 0) {
      size_t kept = (static_cast<size_t>(n) + o.stride - 1) / o.stride;
      if (o.max_frames) kept = std::min(kept, o.max_frames);
      count_ = kept;
    }
  }

  std::optional<Frame> next() override {
    if (done_ || (options_.max_frames && produced_ >= options_.max_frames)) return std::nullopt;
    // A resumed run's frames: passed over, their timestamps kept for the fallback's order.
    while (produced_ < options_.skip) {
      if (!next_kept_frame() || !cap_.grab()) return finish();
      timestamp_seconds();
      ++frame_number_;
      ++produced_;
    }
    if (!next_kept_frame()) return finish();
    cv::Mat bgr;
    bool ok = false;
    try {
      ok = cap_.read(bgr);
    } catch (const cv::Exception& e) {
      throw FrameSourceError(path_ + ": frame " + std::to_string(frame_number_) + " cannot be decoded (" + e.err + ")");
    }
    if (!ok || bgr.empty()) return finish();
    Frame f;
    f.index = produced_;
    f.source_index = frame_number_;
    char name[32];
    std::snprintf(name, sizeof name, "frame_%06zu", frame_number_);
    f.name = name;
    f.source = path_;
    f.timestamp = timestamp_seconds();
    try {
      fill_preprocessed(f, rgb_from_mat(bgr, path_ + " frame " + std::to_string(frame_number_)), options_.size);
    } catch (const ImageDecodeError& e) {
      throw FrameSourceError(e.what());
    }
    guard_.check(f);
    stamp_capture_time(f);
    ++frame_number_;
    ++produced_;
    return f;
  }

  std::optional<size_t> frame_count() const override { return count_; }
  std::string description() const override {
    std::string d = "video " + path_;
    if (count_) d += " (about " + std::to_string(*count_) + " frames";
    if (fps_ > 0) d += (count_ ? ", " : " (") + std::to_string(fps_) + " fps";
    if (count_ || fps_ > 0) d += ")";
    return d;
  }

 private:
  // Skips to the next kept frame (grab() avoids the colour conversion); false at the end.
  bool next_kept_frame() {
    while (frame_number_ % options_.stride != 0) {
      if (!cap_.grab()) return false;
      ++frame_number_;
    }
    return true;
  }

  std::optional<Frame> finish() {
    done_ = true;
    if (produced_ == 0) throw FrameSourceError(path_ + ": the video has no decodable frames");
    return std::nullopt;
  }

  // After read(), FFmpeg's CAP_PROP_POS_MSEC is the PTS of the frame just read. Fall
  // back to frame number / fps (or the frame number) where a backend reports nothing.
  double timestamp_seconds() {
    const double ms = cap_.get(cv::CAP_PROP_POS_MSEC);
    double t = ms / 1000.0;
    const bool usable = std::isfinite(ms) && ms >= 0 && (produced_ == 0 || t > last_timestamp_);
    if (!usable) t = fps_ > 0 ? static_cast<double>(frame_number_) / fps_ : static_cast<double>(frame_number_);
    last_timestamp_ = t;
    return t;
  }

  std::string path_;
  FrameSourceOptions options_;
  cv::VideoCapture cap_;
  double fps_ = 0;
  std::optional<size_t> count_;
  size_t frame_number_ = 0;
  size_t produced_ = 0;
  double last_timestamp_ = -1;
  bool done_ = false;
  SizeGuard guard_;
};

class PrefetchingSource final : public FrameSource {
 public:
  PrefetchingSource(std::unique_ptr<FrameSource> inner, size_t depth)
      : inner_(std::move(inner)), depth_(std::max<size_t>(depth, 1)), count_(inner_->frame_count()),
        description_(inner_->description()) {
    worker_ = std::thread([this] { run(); });
  }

  ~PrefetchingSource() override {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
    }
    cv_.notify_all();
    worker_.join();
  }

  std::optional<Frame> next() override {
    std::unique_lock<std::mutex> lock(mutex_);
    cv_.wait(lock, [this] { return !queue_.empty() || finished_; });
    if (!queue_.empty()) {
      Frame f = std::move(queue_.front());
      queue_.pop_front();
      cv_.notify_all();
      return f;
    }
    if (error_) {
      std::exception_ptr e = error_;
      error_ = nullptr;  // reported once; later calls see the end
      std::rethrow_exception(e);
    }
    return std::nullopt;
  }

  std::optional<size_t> frame_count() const override { return count_; }
  std::string description() const override { return description_; }

 private:
  void run() {
    for (;;) {
      {
        std::unique_lock<std::mutex> lock(mutex_);
        cv_.wait(lock, [this] { return queue_.size() < depth_ || stop_; });
        if (stop_) break;
      }
      std::optional<Frame> f;
      std::exception_ptr error;
      try {
        f = inner_->next();
      } catch (...) {
        error = std::current_exception();
      }
      std::lock_guard<std::mutex> lock(mutex_);
      if (f) {
        queue_.push_back(std::move(*f));
      } else {
        error_ = error;
        break;
      }
      cv_.notify_all();
    }
    std::lock_guard<std::mutex> lock(mutex_);
    finished_ = true;
    cv_.notify_all();
  }

  std::unique_ptr<FrameSource> inner_;
  const size_t depth_;
  const std::optional<size_t> count_;
  const std::string description_;
  std::mutex mutex_;
  std::condition_variable cv_;
  std::deque<Frame> queue_;
  std::exception_ptr error_;
  bool finished_ = false;
  bool stop_ = false;
  std::thread worker_;  // last: started after every member it uses exists
};

}  // namespace

double unix_now() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

void stamp_capture_time(Frame& f) {
  f.captured_at = std::chrono::steady_clock::now();
  f.capture_unix_s = unix_now();
}

void fill_preprocessed(Frame& f, const preprocess::RgbImage& decoded, int size) {
  f.source_width = decoded.width;
  f.source_height = decoded.height;
  try {
    f.rgb = preprocess::official_resize(decoded, size);
  } catch (const preprocess::PreprocessError& e) {
    throw FrameSourceError(f.source + ": " + e.what());
  }
  f.chw = preprocess::to_model_input_chw(f.rgb);
}

std::string resolve_image_dir(const std::string& input, const std::string& camera) {
  const fs::path root(input);
  if (!fs::exists(root)) throw FrameSourceError(input + ": no such file or folder");
  if (!is_dir(root)) throw FrameSourceError(input + ": not a folder");
  const fs::path images = root / "images";
  if (!is_dir(images)) {
    if (!camera.empty())
      throw FrameSourceError("a camera ('" + camera + "') was named but " + input +
                             " has no images/<camera>/ folders");
    return root.string();
  }
  const std::vector<std::string> cams = sorted_subdirs(images);
  if (!camera.empty()) {
    if (!is_dir(images / camera))
      throw FrameSourceError("camera '" + camera + "' not found in " + images.string() + " (cameras: " +
                             join_names(cams) + ")");
    return (images / camera).string();
  }
  if (!direct_image_files(images).empty() || cams.empty()) return images.string();
  // Official rule: more than ten "cameras" holding one image each are really one frame
  // per folder; the sequence is then read from images/ itself (nested rule).
  if (cams.size() > 10) {
    bool one_each = true;
    for (const auto& c : cams) one_each = one_each && direct_image_files(images / c).size() == 1;
    if (one_each) return images.string();
  }
  return (images / cams.front()).string();
}

std::vector<std::string> list_image_files(const std::string& dir) {
  const fs::path d(dir);
  if (!is_dir(d)) throw FrameSourceError(dir + ": not a folder");
  auto files = direct_image_files(d);
  if (!files.empty()) return files;
  for (const auto& child : sorted_subdirs(d)) {
    auto inner = direct_image_files(d / child);
    if (!inner.empty()) files.push_back(inner.front());
  }
  if (!files.empty()) return files;
  return direct_image_files(d, /*any_case=*/true);
}

Frame load_image_frame(const std::string& path, int size) {
  Frame f;
  f.source = path;
  f.name = fs::path(path).stem().string();
  preprocess::RgbImage decoded;
  try {
    decoded = decode_image_file(path);
  } catch (const ImageDecodeError& e) {
    throw FrameSourceError(e.what());
  }
  fill_preprocessed(f, decoded, size);
  return f;
}

std::unique_ptr<FrameSource> open_image_files(std::vector<std::string> files, const FrameSourceOptions& o,
                                              std::string label) {
  check_options(o);
  std::vector<ImageFileSource::Entry> entries;
  for (size_t i = 0; i < files.size(); i += o.stride) {
    if (o.max_frames && entries.size() >= o.max_frames) break;
    entries.push_back({files[i], i});
  }
  if (entries.empty()) throw FrameSourceError(label + ": no images");
  return std::make_unique<ImageFileSource>(std::move(entries), o.size, std::move(label), o.skip);
}

std::unique_ptr<FrameSource> open_image_folder(const std::string& input, const FrameSourceOptions& o) {
  check_options(o);
  const std::string dir = resolve_image_dir(input, o.camera);
  auto files = list_image_files(dir);
  if (files.empty()) {
    std::error_code ec;
    const bool empty = fs::is_empty(dir, ec);
    throw FrameSourceError(dir + (empty ? ": the folder is empty" : ": no images (looked for *.png, then *.jpg, then *.jpeg)"));
  }
  return open_image_files(std::move(files), o, "image folder " + dir);
}

std::unique_ptr<FrameSource> open_video(const std::string& path, const FrameSourceOptions& o) {
  check_options(o);
  std::error_code ec;
  if (!fs::exists(path, ec)) throw FrameSourceError(path + ": no such file or folder");
  if (is_dir(path)) throw FrameSourceError(path + ": is a folder, not a video");
  return std::make_unique<VideoSource>(path, o);
}

std::unique_ptr<FrameSource> open_frame_source(const std::string& input, const FrameSourceOptions& o) {
  std::error_code ec;
  if (!fs::exists(input, ec)) throw FrameSourceError(input + ": no such file or folder");
  if (is_dir(input)) return open_image_folder(input, o);
  if (is_image_name(fs::path(input).filename().string()))
    return open_image_files({input}, o, "image " + input);
  return open_video(input, o);
}

std::unique_ptr<FrameSource> prefetching(std::unique_ptr<FrameSource> inner, size_t depth) {
  return std::make_unique<PrefetchingSource>(std::move(inner), depth);
}

}  // namespace longstream::io
