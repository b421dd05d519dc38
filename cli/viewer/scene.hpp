#pragma once
// What the viewer shows, whichever source it comes from: a finished run folder
// (run_folder_scene.hpp, `longstream view`) or the frames of a run in progress
// (live_scene.hpp, `longstream run --view`). The server (viewer_server.hpp) only asks
// these questions, from its own threads, so both kinds must be thread-safe.
#include <chrono>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace longstream::cli::viewer {

enum class Branch { PointHead, DptUnproj };
const char* branch_name(Branch b);  // "point_head", "dpt_unproj"

enum class FrameImage { Rgb, DepthPreview };

struct PointQuery {
  Branch branch = Branch::PointHead;
  std::optional<int64_t> frame;  // nullopt: every frame
  size_t budget = 300000;        // at most this many points come back
  float min_confidence = 0;      // 0: no threshold
};

struct PointSet {
  std::vector<float> xyz;    // N*3, world coordinates
  std::vector<uint8_t> rgb;  // N*3
  size_t matched = 0;        // points that passed the threshold, before the budget
  size_t size() const { return xyz.size() / 3; }
};

// A query the scene cannot answer (a frame it does not have, a confidence it did not
// store): the message is one line for the page, sent with a 4xx status.
struct SceneRefusal : std::runtime_error {
  SceneRefusal(int status_, const std::string& message) : std::runtime_error(message), status(status_) {}
  int status;
};

class Scene {
 public:
  virtual ~Scene() = default;
  // Everything the page needs besides points and images: frames with their cameras,
  // which branches / previews / confidences exist (and why not), the run's summary.
  virtual nlohmann::json describe() const = 0;
  // Throws SceneRefusal for queries it cannot answer.
  virtual PointSet points(const PointQuery& query) const = 0;
  // PNG bytes, or nullopt when the scene has no such image for that frame.
  virtual std::optional<std::string> image(int64_t frame, FrameImage kind) const = 0;

  // Live scenes change: version() grows with every frame; wait_for_change blocks (at most
  // `timeout`) until it differs from `seen`. A finished run never changes.
  virtual bool live() const { return false; }
  virtual uint64_t version() const { return 0; }
  virtual uint64_t wait_for_change(uint64_t seen, std::chrono::milliseconds timeout) const;
  // The newest frame's event for the page (frame, counts, FPS, latency); and whether the
  // run has ended (no more events will come).
  virtual nlohmann::json latest_event() const { return nlohmann::json::object(); }
  virtual bool ended() const { return true; }
};

// Keeps at most `budget` of the points (uniformly, a fixed seed: the same query gives
// the same points), in place.
void reduce_to_budget(PointSet& set, size_t budget, uint64_t seed);

// The binary body of /api/points: "LSP1", u32 N, u32 matched, u32 0, then N*3 f32 xyz,
// then N*3 u8 rgb padded with zeros to a multiple of 4 (all little-endian).
std::string encode_points(const PointSet& set);

}  // namespace longstream::cli::viewer
