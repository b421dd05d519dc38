#include "io/formats/colmap_model.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>
#include <ostream>
#include <stdexcept>

#include "io/formats/atomic_file.hpp"

namespace longstream::io {
namespace {

constexpr int kPinholeModelId = 1;

class BinaryOut {
 public:
  explicit BinaryOut(const std::string& path) : file_(path) {}
  template <typename T>
  void put(T v) {
    char b[sizeof(T)];
    std::memcpy(b, &v, sizeof(T));  // the host is little-endian (x86-64, ARM64)
    file_.stream().write(b, sizeof(T));
  }
  void put_string(const std::string& s) { file_.stream().write(s.c_str(), std::streamsize(s.size() + 1)); }
  void close() { file_.commit(); }

 private:
  AtomicFile file_;
};

// Shortest text that reads back to the same double.
std::string num(double v) {
  char b[32];
  const auto r = std::to_chars(b, b + sizeof b, v);
  return std::string(b, r.ptr);
}

}  // namespace

void write_colmap_binary(const ColmapModel& m, const std::string& dir) {
  {
    BinaryOut out(dir + "/cameras.bin");
    out.put<uint64_t>(m.cameras.size());
    for (const auto& c : m.cameras) {
      out.put<uint32_t>(c.id);
      out.put<int32_t>(kPinholeModelId);
      out.put<uint64_t>(c.width);
      out.put<uint64_t>(c.height);
      for (double p : {c.fx, c.fy, c.cx, c.cy}) out.put<double>(p);
    }
    out.close();
  }
  {
    BinaryOut out(dir + "/images.bin");
    out.put<uint64_t>(m.images.size());
    for (const auto& im : m.images) {
      out.put<uint32_t>(im.id);
      for (double q : im.qvec) out.put<double>(q);
      for (double t : im.tvec) out.put<double>(t);
      out.put<uint32_t>(im.camera_id);
      out.put_string(im.name);
      out.put<uint64_t>(im.points2D.size());
      for (const auto& p : im.points2D) {
        out.put<double>(p.x);
        out.put<double>(p.y);
        out.put<int64_t>(p.point3D_id);
      }
    }
    out.close();
  }
  BinaryOut out(dir + "/points3D.bin");
  out.put<uint64_t>(m.points.size());
  for (const auto& p : m.points) {
    out.put<uint64_t>(p.id);
    for (double x : p.xyz) out.put<double>(x);
    for (uint8_t c : p.rgb) out.put<uint8_t>(c);
    out.put<double>(p.error);
    out.put<uint64_t>(1);  // track length
    out.put<uint32_t>(p.image_id);
    out.put<uint32_t>(p.point2D_idx);
  }
  out.close();
}

void write_colmap_text(const ColmapModel& m, const std::string& dir) {
  {
    AtomicFile file(dir + "/cameras.txt");
    std::ostream& out = file.stream();
    out << "# Camera list with one line of data per camera:\n"
        << "#   CAMERA_ID, MODEL, WIDTH, HEIGHT, PARAMS[]\n"
        << "# Number of cameras: " << m.cameras.size() << "\n";
    for (const auto& c : m.cameras)
      out << c.id << " PINHOLE " << c.width << " " << c.height << " " << num(c.fx) << " " << num(c.fy) << " "
          << num(c.cx) << " " << num(c.cy) << "\n";
    file.commit();
  }
  {
    AtomicFile file(dir + "/images.txt");
    std::ostream& out = file.stream();
    size_t observations = 0;
    for (const auto& im : m.images) observations += im.points2D.size();
    out << "# Image list with two lines of data per image:\n"
        << "#   IMAGE_ID, QW, QX, QY, QZ, TX, TY, TZ, CAMERA_ID, NAME\n"
        << "#   POINTS2D[] as (X, Y, POINT3D_ID)\n"
        << "# Number of images: " << m.images.size() << ", mean observations per image: "
        << (m.images.empty() ? 0.0 : double(observations) / double(m.images.size())) << "\n";
    for (const auto& im : m.images) {
      out << im.id;
      for (double q : im.qvec) out << " " << num(q);
      for (double t : im.tvec) out << " " << num(t);
      out << " " << im.camera_id << " " << im.name << "\n";
      for (size_t k = 0; k < im.points2D.size(); ++k) {
        const auto& p = im.points2D[k];
        out << (k ? " " : "") << num(p.x) << " " << num(p.y) << " " << p.point3D_id;
      }
      out << "\n";
    }
    file.commit();
  }
  AtomicFile file(dir + "/points3D.txt");
  std::ostream& out = file.stream();
  out << "# 3D point list with one line of data per point:\n"
      << "#   POINT3D_ID, X, Y, Z, R, G, B, ERROR, TRACK[] as (IMAGE_ID, POINT2D_IDX)\n"
      << "# Number of points: " << m.points.size() << ", mean track length: " << (m.points.empty() ? 0 : 1) << "\n";
  for (const auto& p : m.points)
    out << p.id << " " << num(p.xyz[0]) << " " << num(p.xyz[1]) << " " << num(p.xyz[2]) << " " << int(p.rgb[0]) << " "
        << int(p.rgb[1]) << " " << int(p.rgb[2]) << " " << num(p.error) << " " << p.image_id << " " << p.point2D_idx
        << "\n";
  file.commit();
}

std::array<double, 4> rotation_to_colmap_quaternion(const std::array<double, 9>& R) {
  // Shepperd's method: start from the largest of w, x, y, z for accuracy.
  const double m00 = R[0], m01 = R[1], m02 = R[2], m10 = R[3], m11 = R[4], m12 = R[5], m20 = R[6], m21 = R[7],
               m22 = R[8];
  const double tr = m00 + m11 + m22;
  std::array<double, 4> q;  // w, x, y, z
  if (tr >= m00 && tr >= m11 && tr >= m22) {
    const double s = 2 * std::sqrt(std::max(0.0, 1 + tr));
    q = {s / 4, (m21 - m12) / s, (m02 - m20) / s, (m10 - m01) / s};
  } else if (m00 >= m11 && m00 >= m22) {
    const double s = 2 * std::sqrt(std::max(0.0, 1 + m00 - m11 - m22));
    q = {(m21 - m12) / s, s / 4, (m01 + m10) / s, (m02 + m20) / s};
  } else if (m11 >= m22) {
    const double s = 2 * std::sqrt(std::max(0.0, 1 + m11 - m00 - m22));
    q = {(m02 - m20) / s, (m01 + m10) / s, s / 4, (m12 + m21) / s};
  } else {
    const double s = 2 * std::sqrt(std::max(0.0, 1 + m22 - m00 - m11));
    q = {(m10 - m01) / s, (m02 + m20) / s, (m12 + m21) / s, s / 4};
  }
  const double norm = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  const double sign = q[0] < 0 ? -1 : 1;
  for (double& v : q) v = sign * v / norm;
  return q;
}

}  // namespace longstream::io
