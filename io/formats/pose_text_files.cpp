#include "io/formats/pose_text_files.hpp"

#include <filesystem>
#include <stdexcept>
#include <vector>

#include "io/formats/python_float.hpp"
#include "io/formats/writer_state.hpp"
#include "engine/pose/rotation.hpp"

namespace longstream::io {

namespace {

struct FileSpec {
  const char* name;
  const char* header;  // nullptr: none
};

const FileSpec kSpecs[] = {{"abs_pose.txt", "# w2c"},
                           {"intri.txt", "# fx fy cx cy"},
                           {"rel_pose.txt", "# tx ty tz qx qy qz qw fov_h fov_w"},
                           {"trajectory_tum.txt", nullptr},
                           {"trajectory_kitti.txt", nullptr},
                           {"frames.txt", "# i source_width source_height name"},
                           {"intri_known.txt", "# fx fy cx cy (given, model pixels)"}};

std::string fmt(double v) { return python_float_repr(v); }

// The fields joined by single spaces, and the newline.
std::string line(const std::vector<std::string>& fields) {
  std::string out;
  for (const auto& field : fields) {
    if (!out.empty()) out += ' ';
    out += field;
  }
  out += '\n';
  return out;
}

}  // namespace

std::string PoseTextWriter::path(File f) const { return dir_ + "/" + kSpecs[f].name; }

void PoseTextWriter::open(const std::string& dir) {
  dir_ = dir;
  for (int f = 0; f < kKnown; ++f) {
    files_[f].open(path(File(f)));
    if (kSpecs[f].header) files_[f].append(line({kSpecs[f].header}));
  }
}

void PoseTextWriter::add(const io::FrameResult& f) {
  if (!is_open()) throw std::logic_error("PoseTextWriter::add before open");
  const std::string i = std::to_string(f.index);
  std::vector<std::string> abs = {i};
  for (float v : f.w2c.R) abs.push_back(fmt(v));
  for (float v : f.w2c.t) abs.push_back(fmt(v));
  files_[kAbs].append(line(abs));

  files_[kIntri].append(line({i, fmt(f.intrinsics.fx), fmt(f.intrinsics.fy), fmt(f.intrinsics.cx), fmt(f.intrinsics.cy)}));

  std::vector<std::string> rel = {i};
  for (float v : f.rel_pose_enc) rel.push_back(fmt(v));
  files_[kRel].append(line(rel));

  const pose::RigidC2W c2w = pose::camera_to_world(f.w2c);
  const auto q = pose::mat_to_quat(c2w.R);
  files_[kTum].append(line({fmt(f.timestamp), fmt(c2w.position[0]), fmt(c2w.position[1]), fmt(c2w.position[2]), fmt(q.x),
                            fmt(q.y), fmt(q.z), fmt(q.w)}));

  std::vector<std::string> kitti;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) kitti.push_back(fmt(c2w.R[3 * r + c]));
    kitti.push_back(fmt(c2w.position[r]));
  }
  files_[kKitti].append(line(kitti));

  files_[kFrames].append(line({i, std::to_string(f.source_width), std::to_string(f.source_height),
                               f.source_name.empty() ? f.stem : f.source_name}));
  if (f.known_intrinsics) {
    if (!files_[kKnown].is_open()) {
      files_[kKnown].open(path(kKnown));
      files_[kKnown].append(line({kSpecs[kKnown].header}));
    }
    const auto& k = *f.known_intrinsics;
    files_[kKnown].append(line({i, fmt(k.fx), fmt(k.fy), fmt(k.cx), fmt(k.cy)}));
  }
}

void PoseTextWriter::close() {
  for (auto& file : files_) file.close();
}

void PoseTextWriter::save(std::ostream& state) const {
  StateOut out(state);
  out.tag("POSE");
  for (const auto& file : files_) {
    out.put<uint8_t>(file.is_open());
    out.put<uint64_t>(file.size());
  }
}

void PoseTextWriter::restore(const std::string& dir, std::istream& state) {
  StateIn in(state);
  in.tag("POSE");
  dir_ = dir;
  for (int f = 0; f < kFiles; ++f) {
    const bool was_open = in.get<uint8_t>() != 0;
    const uint64_t length = in.get<uint64_t>();
    if (was_open) {
      files_[f].reopen(path(File(f)), length);
    } else {
      // Created after the checkpoint (intri_known.txt): the resumed run starts it again.
      std::error_code ec;
      std::filesystem::remove(path(File(f)), ec);
    }
  }
}

}  // namespace longstream::io
