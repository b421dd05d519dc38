#pragma once
// A finished run folder (docs/outputs.md) as a viewer scene, read on demand so a long run
// never has to fit in memory:
//   cameras      poses/abs_pose.txt, intri.txt (intri_known.txt where the run used it)
//   points       points/<branch>/frame_%06d.ply per frame, with points/<branch>_conf/
//                frame_%06d.npy for the confidence threshold; without per-frame files
//                (--frame-files no, live sources) the merged points/<branch>_full.ply,
//                all frames only and without confidences
//   previews     images/rgb/frame_%06d.png, depth/dpt_plasma/frame_%06d.png
//   summary      summary.json (a run interrupted before writing it still shows)
// What is missing is listed in describe()["unavailable"], for the page to say.
#include <map>
#include <string>

#include "io/writers/run_folder.hpp"
#include "cli/viewer/scene.hpp"

namespace longstream::cli::viewer {

class RunFolderScene : public Scene {
 public:
  // Throws std::runtime_error (one line) when `dir` is not a run folder.
  explicit RunFolderScene(const std::string& dir);

  nlohmann::json describe() const override;
  PointSet points(const PointQuery& query) const override;
  std::optional<std::string> image(int64_t frame, FrameImage kind) const override;

 private:
  struct BranchFiles {
    std::map<int64_t, size_t> frame_points;  // frames with a per-frame PLY: its vertex count
    size_t frames_with_confidence = 0;
    bool merged = false;  // points/<branch>_full.ply
    size_t merged_points = 0;
  };
  const BranchFiles& files(Branch b) const { return b == Branch::PointHead ? point_head_ : dpt_unproj_; }
  std::string frame_file(const char* sub, int64_t index, const char* ext) const;
  PointSet frame_points(Branch b, int64_t index, float min_confidence) const;

  std::string dir_;
  io::RunFolder run_;
  nlohmann::json summary_;
  int width_ = 0, height_ = 0;  // model input, from summary.json (0 when unknown)
  BranchFiles point_head_, dpt_unproj_;
  size_t rgb_frames_ = 0, depth_frames_ = 0;
};

// The vertex count in a binary PLY's header ("element vertex N"); throws on a file that
// is not one.
size_t ply_vertex_count(const std::string& path);

}  // namespace longstream::cli::viewer
