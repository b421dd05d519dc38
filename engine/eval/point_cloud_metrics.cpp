#include "engine/eval/point_cloud_metrics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <string>

#include "engine/eval/kd_tree.hpp"
#include "engine/random/numpy_generator.hpp"

namespace longstream::eval {

std::vector<Point3d> to_points3d(std::span<const float> xyz) {
  if (xyz.size() % 3 != 0)
    throw std::invalid_argument("point cloud has " + std::to_string(xyz.size()) + " values, not a multiple of 3");
  std::vector<Point3d> out(xyz.size() / 3);
  for (size_t i = 0; i < out.size(); ++i) out[i] = {xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]};
  return out;
}

namespace {

// floor(x) as NumPy's astype(int64) gives it on x86-64, without the undefined behaviour of
// an out-of-range cast in C++: values outside the int64 range (from a cloud with huge
// coordinates) all become INT64_MIN, as the hardware conversion NumPy uses does.
int64_t voxel_index(double x) {
  const double f = std::floor(x);
  if (!(f >= -9223372036854775808.0 && f < 9223372036854775808.0)) return std::numeric_limits<int64_t>::min();
  return static_cast<int64_t>(f);
}

}  // namespace

std::vector<Point3d> voxel_filter(std::span<const Point3d> points, double voxel_size) {
  if (!(voxel_size > 0) || points.empty()) return {points.begin(), points.end()};
  struct Key {
    std::array<int64_t, 3> cell;
    size_t index;
  };
  std::vector<Key> keys(points.size());
  for (size_t i = 0; i < points.size(); ++i) {
    for (int k = 0; k < 3; ++k) keys[i].cell[k] = voxel_index(points[i][k] / voxel_size);
    keys[i].index = i;
  }
  // Stable sort by cell: the first of every run is the cell's first point in input order.
  std::stable_sort(keys.begin(), keys.end(), [](const Key& a, const Key& b) { return a.cell < b.cell; });
  std::vector<size_t> keep;
  for (size_t i = 0; i < keys.size(); ++i)
    if (i == 0 || keys[i].cell != keys[i - 1].cell) keep.push_back(keys[i].index);
  std::sort(keep.begin(), keep.end());
  std::vector<Point3d> out;
  out.reserve(keep.size());
  for (size_t i : keep) out.push_back(points[i]);
  return out;
}

std::vector<Point3d> random_subset(std::span<const Point3d> points, size_t max_points, uint64_t seed) {
  if (points.size() <= max_points) return {points.begin(), points.end()};
  // The official subset: default_rng(seed).choice(n, max_points, replace=False), in order.
  const auto idx = random::NumpyGenerator(seed).choice_without_replacement(int64_t(points.size()), int64_t(max_points));
  std::vector<Point3d> out(max_points);
  for (size_t i = 0; i < max_points; ++i) out[i] = points[size_t(idx[i])];
  return out;
}

std::vector<Point3d> prepare_point_cloud(std::span<const Point3d> points, std::optional<size_t> max_points,
                                         std::optional<double> voxel_size, uint64_t seed) {
  std::vector<Point3d> finite;
  finite.reserve(points.size());
  for (const auto& p : points)
    if (std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2])) finite.push_back(p);
  if (voxel_size) finite = voxel_filter(finite, *voxel_size);
  if (max_points) finite = random_subset(finite, *max_points, seed);
  return finite;
}

std::vector<double> nearest_distances(std::span<const Point3d> queries, std::span<const Point3d> targets) {
  if (targets.empty()) throw std::invalid_argument("nearest neighbours in an empty point cloud");
  std::vector<double> out(queries.size());
  // Below ~1e6 pair evaluations a scan is faster than building a tree.
  if (double(queries.size()) * double(targets.size()) <= 1e6) {
    for (size_t i = 0; i < queries.size(); ++i) {
      double best = std::numeric_limits<double>::infinity();
      for (const auto& t : targets) {
        const double dx = queries[i][0] - t[0], dy = queries[i][1] - t[1], dz = queries[i][2] - t[2];
        best = std::min(best, dx * dx + dy * dy + dz * dz);
      }
      out[i] = std::sqrt(best);
    }
    return out;
  }
  const KdTree3 tree(targets);
  for (size_t i = 0; i < queries.size(); ++i) out[i] = std::sqrt(tree.nearest_squared(queries[i]));
  return out;
}

std::optional<PointCloudMetrics> chamfer_and_f1(std::span<const Point3d> pred_in, std::span<const Point3d> gt_in,
                                                const PointCloudOptions& o) {
  const auto pred = prepare_point_cloud(pred_in, o.max_points, o.voxel_size, o.seed);
  const auto gt = prepare_point_cloud(gt_in, o.max_points, o.voxel_size, o.seed + 1);
  if (pred.empty() || gt.empty()) return std::nullopt;
  const auto d_pred = nearest_distances(pred, gt);
  const auto d_gt = nearest_distances(gt, pred);
  auto mean = [](const std::vector<double>& v) { return std::accumulate(v.begin(), v.end(), 0.0) / double(v.size()); };
  auto below = [&](const std::vector<double>& v) {
    return double(std::count_if(v.begin(), v.end(), [&](double d) { return d < o.threshold; })) / double(v.size());
  };
  PointCloudMetrics m;
  m.acc = mean(d_pred);
  m.comp = mean(d_gt);
  m.cd = m.acc + m.comp;
  m.precision = below(d_pred);
  m.recall = below(d_gt);
  const double denom = m.precision + m.recall;
  m.f1 = denom <= 0 ? 0.0 : 2.0 * m.precision * m.recall / denom;
  m.threshold = o.threshold;
  m.num_pred = pred.size();
  m.num_gt = gt.size();
  return m;
}

}  // namespace longstream::eval
