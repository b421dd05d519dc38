#include "cli/viewer/live_scene.hpp"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "io/writers/image_files.hpp"
#include "cli/viewer/scene_json.hpp"
#include "engine/pose/unproject.hpp"
#include "engine/random/numpy_generator.hpp"

namespace longstream::cli::viewer {

namespace {

std::string encode_png(const std::vector<uint8_t>& rgb, int height, int width) {
  cv::Mat img(height, width, CV_8UC3, const_cast<uint8_t*>(rgb.data())), bgr;
  cv::cvtColor(img, bgr, cv::COLOR_RGB2BGR);
  std::vector<uint8_t> png;
  if (!cv::imencode(".png", bgr, png)) throw std::runtime_error("cannot encode a PNG preview");
  return std::string(png.begin(), png.end());
}

}  // namespace

LiveScene::LiveScene(std::string name, io::PointFilter filter) : name_(std::move(name)), filter_(filter) {}

void LiveScene::add_points(BranchPoints& branch, int64_t index, const std::vector<float>& world,
                           std::span<const float> conf, std::span<const uint8_t> rgb, std::span<const uint8_t> keep) {
  std::vector<size_t> kept;
  for (size_t i = 0; i < keep.size(); ++i)
    if (keep[i]) kept.push_back(i);
  if (kept.size() > kPointsPerFrame) {
    auto pick = random::NumpyGenerator(uint64_t(index)).choice_without_replacement(int64_t(kept.size()),
                                                                                  int64_t(kPointsPerFrame));
    std::sort(pick.begin(), pick.end());
    std::vector<size_t> chosen;
    for (int64_t p : pick) chosen.push_back(kept[size_t(p)]);
    kept.swap(chosen);
  }
  auto fp = std::make_shared<FramePoints>();
  fp->index = index;
  for (size_t i : kept) {
    fp->xyz.insert(fp->xyz.end(), &world[3 * i], &world[3 * i] + 3);
    fp->conf.push_back(conf.empty() ? 1.0f : conf[i]);
    if (rgb.empty())
      fp->rgb.insert(fp->rgb.end(), {200, 200, 200});
    else
      fp->rgb.insert(fp->rgb.end(), &rgb[3 * i], &rgb[3 * i] + 3);
  }
  std::lock_guard lock(mutex_);
  branch.confidence = !conf.empty();
  branch.total += kept.size();
  branch.frames.push_back(std::move(fp));
  while (branch.total > kMaxPoints && branch.frames.size() > 1) {
    branch.total -= branch.frames.front()->conf.size();
    branch.frames.pop_front();
  }
}

void LiveScene::add_frame(const io::FrameResult& f, const LiveFrameStats& stats) {
  const size_t n = size_t(f.height) * size_t(f.width);
  // The heavy part (world points, sampling) outside the lock; viewers only wait for the swap.
  if (f.points_cam.size() == 3 * n) {
    const auto world = pose::camera_points_to_world(f.points_cam, f.w2c);
    add_points(point_head_, f.index, world, f.points_conf, f.rgb, io::select_points(filter_, f.points_conf, f.sky_mask, n));
  }
  if (f.depth.size() == n) {
    const auto world = pose::unproject_depth_to_world(f.depth, f.height, f.width, f.camera_intrinsics(), f.w2c);
    add_points(dpt_unproj_, f.index, world, f.depth_conf, f.rgb, io::select_points(filter_, f.depth_conf, f.sky_mask, n));
  }
  std::vector<float> depth = f.depth;
  if (!f.sky_mask.empty() && depth.size() == n)
    for (size_t p = 0; p < n; ++p)
      if (!f.sky_mask[p]) depth[p] = 0;  // as the run's depth outputs
  auto camera = camera_json(f.index, f.w2c, f.camera_intrinsics());
  camera["rgb"] = !f.rgb.empty();
  camera["depth"] = !f.depth.empty();
  {
    std::lock_guard lock(mutex_);
    cameras_.push_back(std::move(camera));
    if (cameras_.size() > kMaxCameras) cameras_.pop_front();
    width_ = f.width;
    height_ = f.height;
    latest_ = f.index;
    latest_rgb_ = f.rgb;
    latest_depth_ = std::move(depth);
    stats_ = stats;
    ++frames_;
    ++version_;
  }
  changed_.notify_all();
}

void LiveScene::finish(const nlohmann::json& summary) {
  {
    std::lock_guard lock(mutex_);
    summary_ = summary;
    ended_ = true;
    ++version_;
  }
  changed_.notify_all();
}

nlohmann::json LiveScene::describe() const {
  std::lock_guard lock(mutex_);
  nlohmann::json d;
  d["mode"] = "live";
  d["name"] = name_;
  d["width"] = width_;
  d["height"] = height_;
  d["frames"] = nlohmann::json::array();
  for (const auto& c : cameras_) {
    auto j = c;
    j["rgb"] = j["depth"] = c["index"] == latest_;  // only the newest frame's images are kept
    for (Branch b : {Branch::PointHead, Branch::DptUnproj}) {
      size_t count = 0;
      for (const auto& fp : branch(b).frames)
        if (fp->index == c["index"]) count = fp->conf.size();
      j["points"][branch_name(b)] = count;
    }
    d["frames"].push_back(j);
  }
  nlohmann::json unavailable = nlohmann::json::array();
  for (Branch b : {Branch::PointHead, Branch::DptUnproj}) {
    const auto& br = branch(b);
    d["branches"][branch_name(b)] = {{"available", !br.frames.empty()},
                                     {"per_frame", !br.frames.empty()},
                                     {"confidence", br.confidence},
                                     {"points", br.total}};
  }
  unavailable.push_back("live: at most " + std::to_string(kPointsPerFrame) + " points per frame and " +
                        std::to_string(kMaxPoints) + " in all are kept for the viewer, and only the newest frame's "
                        "images (the run's own outputs are complete)");
  if (frames_ > cameras_.size())
    unavailable.push_back("live: only the newest " + std::to_string(kMaxCameras) + " cameras are kept");
  d["unavailable"] = unavailable;
  nlohmann::json s = summary_figures(summary_);
  s["frames"] = frames_;
  s["fps"] = stats_.fps;
  s["latency_ms"] = stats_.latency_ms;
  s["frames_dropped"] = stats_.frames_dropped;
  s["ended"] = ended_;
  d["summary"] = s;
  d["latest"] = latest_;
  return d;
}

PointSet LiveScene::points(const PointQuery& q) const {
  std::vector<std::shared_ptr<const FramePoints>> frames;
  {
    std::lock_guard lock(mutex_);
    const auto& br = branch(q.branch);
    if (q.min_confidence > 0 && !br.confidence)
      throw SceneRefusal(409, std::string("this run has no ") + branch_name(q.branch) + " confidences");
    for (const auto& fp : br.frames)
      if (!q.frame || fp->index == *q.frame) frames.push_back(fp);
  }
  if (q.frame && frames.empty()) throw SceneRefusal(404, "no points kept for frame " + std::to_string(*q.frame));
  PointSet set;
  for (const auto& fp : frames)
    for (size_t i = 0; i < fp->conf.size(); ++i) {
      if (q.min_confidence > 0 && !(fp->conf[i] >= q.min_confidence)) continue;
      set.xyz.insert(set.xyz.end(), &fp->xyz[3 * i], &fp->xyz[3 * i] + 3);
      set.rgb.insert(set.rgb.end(), &fp->rgb[3 * i], &fp->rgb[3 * i] + 3);
    }
  const uint64_t seed = q.frame ? uint64_t(*q.frame) : 0;
  set.matched = set.size();
  reduce_to_budget(set, q.budget, seed);
  return set;
}

std::optional<std::string> LiveScene::image(int64_t frame, FrameImage kind) const {
  std::vector<uint8_t> rgb;
  std::vector<float> depth;
  int h = 0, w = 0;
  {
    std::lock_guard lock(mutex_);
    if (frame != latest_) return std::nullopt;
    h = height_;
    w = width_;
    if (kind == FrameImage::Rgb)
      rgb = latest_rgb_;
    else
      depth = latest_depth_;
  }
  if (kind == FrameImage::Rgb) {
    if (rgb.empty()) return std::nullopt;
    return encode_png(rgb, h, w);
  }
  if (depth.empty()) return std::nullopt;
  return encode_png(io::plasma_depth_preview(depth, h, w), h, w);
}

uint64_t LiveScene::version() const {
  std::lock_guard lock(mutex_);
  return version_;
}

uint64_t LiveScene::wait_for_change(uint64_t seen, std::chrono::milliseconds timeout) const {
  std::unique_lock lock(mutex_);
  changed_.wait_for(lock, timeout, [&] { return version_ != seen; });
  return version_;
}

nlohmann::json LiveScene::latest_event() const {
  std::lock_guard lock(mutex_);
  return {{"frame", latest_},       {"frames", frames_},
          {"fps", stats_.fps},      {"latency_ms", stats_.latency_ms},
          {"frames_dropped", stats_.frames_dropped}, {"ended", ended_}};
}

bool LiveScene::ended() const {
  std::lock_guard lock(mutex_);
  return ended_;
}

}  // namespace longstream::cli::viewer
