#include "engine/eval/trajectory_metrics.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace longstream::eval {

ErrorStats error_stats(std::vector<double> e) {
  ErrorStats s;
  s.count = e.size();
  if (e.empty()) return s;
  double sum = 0, sum_sq = 0;
  for (double v : e) {
    sum += v;
    sum_sq += v * v;
    s.max = std::max(s.max, v);
  }
  s.mean = sum / double(e.size());
  s.rmse = std::sqrt(sum_sq / double(e.size()));
  std::sort(e.begin(), e.end());
  const size_t n = e.size();
  s.median = n % 2 ? e[n / 2] : 0.5 * (e[n / 2 - 1] + e[n / 2]);
  return s;
}

AteResult absolute_trajectory_error(std::span<const Vec3d> pred, std::span<const Vec3d> gt,
                                    bool align_scale) {
  AteResult r;
  r.align_scale = align_scale;
  r.alignment = align_umeyama(pred, gt, align_scale);
  std::vector<double> err(pred.size());
  for (size_t i = 0; i < pred.size(); ++i) {
    const Vec3d p = r.alignment.apply(pred[i]);
    const double dx = p[0] - gt[i][0], dy = p[1] - gt[i][1], dz = p[2] - gt[i][2];
    err[i] = std::sqrt(dx * dx + dy * dy + dz * dz);
  }
  r.error = error_stats(std::move(err));
  return r;
}

namespace {

Mat3d mul(const Mat3d& a, const Mat3d& b) {
  Mat3d c{};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k) c[3 * i + j] += a[3 * i + k] * b[3 * k + j];
  return c;
}

Mat3d transpose(const Mat3d& a) { return {a[0], a[3], a[6], a[1], a[4], a[7], a[2], a[5], a[8]}; }

Vec3d mulv(const Mat3d& a, const Vec3d& v) {
  return {a[0] * v[0] + a[1] * v[1] + a[2] * v[2], a[3] * v[0] + a[4] * v[1] + a[5] * v[2],
          a[6] * v[0] + a[7] * v[1] + a[8] * v[2]};
}

// A^-1 B for rigid motions.
PoseC2W between(const PoseC2W& a, const PoseC2W& b) {
  const Mat3d at = transpose(a.R);
  PoseC2W out;
  out.R = mul(at, b.R);
  out.position = mulv(at, {b.position[0] - a.position[0], b.position[1] - a.position[1],
                           b.position[2] - a.position[2]});
  return out;
}

}  // namespace

RpeResult relative_pose_error(std::span<const PoseC2W> pred, std::span<const PoseC2W> gt,
                              const Similarity& alignment) {
  if (pred.size() != gt.size())
    throw std::invalid_argument("RPE needs matching trajectories, got " + std::to_string(pred.size()) +
                                " and " + std::to_string(gt.size()) + " poses");
  std::vector<PoseC2W> aligned(pred.size());
  for (size_t i = 0; i < pred.size(); ++i) {
    aligned[i].R = mul(alignment.R, pred[i].R);
    aligned[i].position = alignment.apply(pred[i].position);
  }
  std::vector<double> trans, rot;
  for (size_t i = 0; i + 1 < pred.size(); ++i) {
    const PoseC2W q = between(gt[i], gt[i + 1]);
    const PoseC2W p = between(aligned[i], aligned[i + 1]);
    const PoseC2W e = between(q, p);
    trans.push_back(std::sqrt(e.position[0] * e.position[0] + e.position[1] * e.position[1] +
                              e.position[2] * e.position[2]));
    const double c = std::clamp((e.R[0] + e.R[4] + e.R[8] - 1.0) / 2.0, -1.0, 1.0);
    rot.push_back(std::acos(c) * 180.0 / 3.14159265358979323846);
  }
  RpeResult r;
  r.translation = error_stats(std::move(trans));
  r.rotation_deg = error_stats(std::move(rot));
  return r;
}

}  // namespace longstream::eval
