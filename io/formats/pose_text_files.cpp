#include "io/formats/pose_text_files.hpp"

#include <stdexcept>

#include "io/formats/python_float.hpp"
#include "engine/pose/rotation.hpp"

namespace longstream::io {

namespace {

void open_file(std::ofstream& f, const std::string& path, const char* header) {
  f.open(path, std::ios::trunc);
  if (!f) throw std::runtime_error("cannot write " + path);
  if (header) f << header << "\n";
}

std::string fmt(double v) { return python_float_repr(v); }

}  // namespace

void PoseTextWriter::open(const std::string& dir) {
  dir_ = dir;
  open_file(abs_, dir + "/abs_pose.txt", "# w2c");
  open_file(intri_, dir + "/intri.txt", "# fx fy cx cy");
  open_file(rel_, dir + "/rel_pose.txt", "# tx ty tz qx qy qz qw fov_h fov_w");
  open_file(tum_, dir + "/trajectory_tum.txt", nullptr);
  open_file(kitti_, dir + "/trajectory_kitti.txt", nullptr);
  open_file(frames_, dir + "/frames.txt", "# i source_width source_height name");
}

void PoseTextWriter::add(const io::FrameResult& f) {
  if (!is_open()) throw std::logic_error("PoseTextWriter::add before open");
  const std::string i = std::to_string(f.index);
  abs_ << i;
  for (float v : f.w2c.R) abs_ << ' ' << fmt(v);
  for (float v : f.w2c.t) abs_ << ' ' << fmt(v);
  abs_ << '\n';

  intri_ << i << ' ' << fmt(f.intrinsics.fx) << ' ' << fmt(f.intrinsics.fy) << ' ' << fmt(f.intrinsics.cx) << ' '
         << fmt(f.intrinsics.cy) << '\n';

  rel_ << i;
  for (float v : f.rel_pose_enc) rel_ << ' ' << fmt(v);
  rel_ << '\n';

  const pose::RigidC2W c2w = pose::camera_to_world(f.w2c);
  const auto q = pose::mat_to_quat(c2w.R);
  tum_ << fmt(f.timestamp) << ' ' << fmt(c2w.position[0]) << ' ' << fmt(c2w.position[1]) << ' '
       << fmt(c2w.position[2]) << ' ' << fmt(q.x) << ' ' << fmt(q.y) << ' ' << fmt(q.z) << ' ' << fmt(q.w) << '\n';

  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) kitti_ << (r || c ? " " : "") << fmt(c2w.R[3 * r + c]);
    kitti_ << ' ' << fmt(c2w.position[r]);
  }
  kitti_ << '\n';

  frames_ << i << ' ' << f.source_width << ' ' << f.source_height << ' ' << (f.source_name.empty() ? f.stem : f.source_name)
          << '\n';
  if (f.known_intrinsics) {
    if (!known_.is_open()) open_file(known_, dir_ + "/intri_known.txt", "# fx fy cx cy (given, model pixels)");
    const auto& k = *f.known_intrinsics;
    known_ << i << ' ' << fmt(k.fx) << ' ' << fmt(k.fy) << ' ' << fmt(k.cx) << ' ' << fmt(k.cy) << '\n';
  }

  for (auto* s : {&abs_, &intri_, &rel_, &tum_, &kitti_, &frames_, &known_}) {
    if (!s->is_open()) continue;
    s->flush();
    if (!*s) throw std::runtime_error("write failed under " + dir_);
  }
}

void PoseTextWriter::close() {
  bool ok = true;
  for (auto* s : {&abs_, &intri_, &rel_, &tum_, &kitti_, &frames_, &known_}) {
    if (!s->is_open()) continue;
    s->flush();
    ok = ok && bool(*s);
    s->close();
  }
  if (!ok) throw std::runtime_error("write failed under " + dir_);
}

}  // namespace longstream::io
