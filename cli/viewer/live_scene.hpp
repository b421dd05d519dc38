#pragma once
// The frames of a run in progress (`longstream run --view`), as a viewer scene. The run
// loop calls add_frame and never waits for a viewer: it samples the frame's points,
// copies its images and swaps them in under a mutex; the server's threads read copies.
// Memory is bounded whatever the run's length:
//   cameras  the newest kMaxCameras frames
//   points   per frame and branch at most kPointsPerFrame (uniform sample of the points the
//            run's masks and filters kept, with their confidences); per branch at most
//            kMaxPoints, the oldest frames' samples dropped first
//   images   the newest frame's RGB and depth only (PNG encoded on request)
#include <condition_variable>
#include <deque>
#include <memory>
#include <mutex>

#include "io/formats/point_selection.hpp"
#include "cli/viewer/scene.hpp"
#include "io/formats/frame_result.hpp"

namespace longstream::cli::viewer {

struct LiveFrameStats {
  double fps = 0;           // processed frames per second so far
  double latency_ms = 0;    // this frame's capture-to-result latency
  size_t frames_dropped = 0;
};

class LiveScene : public Scene {
 public:
  static constexpr size_t kMaxCameras = 20000;
  static constexpr size_t kPointsPerFrame = 20000;
  static constexpr size_t kMaxPoints = 1000000;

  // `filter`: the run's confidence filter, applied as the run's point outputs apply it.
  LiveScene(std::string name, io::PointFilter filter);

  void add_frame(const io::FrameResult& frame, const LiveFrameStats& stats);
  // The run has ended: `summary` is its summary.json content; viewers get an end event.
  void finish(const nlohmann::json& summary);

  nlohmann::json describe() const override;
  PointSet points(const PointQuery& query) const override;
  std::optional<std::string> image(int64_t frame, FrameImage kind) const override;
  bool live() const override { return true; }
  uint64_t version() const override;
  uint64_t wait_for_change(uint64_t seen, std::chrono::milliseconds timeout) const override;
  nlohmann::json latest_event() const override;
  bool ended() const override;

 private:
  struct FramePoints {
    int64_t index = 0;
    std::vector<float> xyz, conf;
    std::vector<uint8_t> rgb;
  };
  struct BranchPoints {
    // Shared and immutable: a query copies the pointers under the lock and reads the
    // points after it, so the run loop never waits for a query's filtering.
    std::deque<std::shared_ptr<const FramePoints>> frames;
    size_t total = 0;
    bool confidence = false;
  };
  void add_points(BranchPoints& branch, int64_t index, const std::vector<float>& world, std::span<const float> conf,
                  std::span<const uint8_t> rgb, std::span<const uint8_t> keep);
  const BranchPoints& branch(Branch b) const { return b == Branch::PointHead ? point_head_ : dpt_unproj_; }

  const std::string name_;
  const io::PointFilter filter_;
  mutable std::mutex mutex_;
  mutable std::condition_variable changed_;
  uint64_t version_ = 0;
  bool ended_ = false;
  std::deque<nlohmann::json> cameras_;
  BranchPoints point_head_, dpt_unproj_;
  int width_ = 0, height_ = 0;
  int64_t latest_ = -1;
  std::vector<uint8_t> latest_rgb_;
  std::vector<float> latest_depth_;
  LiveFrameStats stats_;
  size_t frames_ = 0;
  nlohmann::json summary_;
};

}  // namespace longstream::cli::viewer
