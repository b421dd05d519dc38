#pragma once
// Chamfer distance and F1 between point clouds (spec section 11.4; official
// prepare_pointcloud / chamfer_and_f1), float64.
#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

namespace longstream::eval {

using Point3d = std::array<double, 3>;

std::vector<Point3d> to_points3d(std::span<const float> xyz);  // N*3 floats -> N points

// Keeps the first point (in input order) of every voxel floor(p / voxel_size), in input
// order, as the official np.unique(..., return_index=True) + sort. voxel_size <= 0: no-op.
std::vector<Point3d> voxel_filter(std::span<const Point3d> points, double voxel_size);

// The official random subset of `max_points` points when there are more: NumPy's
// default_rng(seed).choice(n, max_points, replace=False), in its order.
std::vector<Point3d> random_subset(std::span<const Point3d> points, size_t max_points, uint64_t seed);

// Finite filter, then the optional voxel filter, then the optional random subset.
std::vector<Point3d> prepare_point_cloud(std::span<const Point3d> points, std::optional<size_t> max_points,
                                         std::optional<double> voxel_size, uint64_t seed);

struct PointCloudOptions {
  double threshold = 0.25;               // F1 distance threshold (metres)
  std::optional<size_t> max_points;      // official evaluate.py uses 100000
  std::optional<double> voxel_size;      // off by default
  uint64_t seed = 0;                     // prediction seed; ground truth uses seed + 1
};

struct PointCloudMetrics {
  double acc = 0;        // mean distance prediction -> ground truth
  double comp = 0;       // mean distance ground truth -> prediction
  double cd = 0;         // acc + comp
  double precision = 0;  // fraction of prediction points closer than threshold
  double recall = 0;     // fraction of ground-truth points closer than threshold
  double f1 = 0;         // 2PR/(P+R), 0 when P + R = 0
  double threshold = 0;
  size_t num_pred = 0, num_gt = 0;  // after preparation
};

// Nearest-neighbour distances, exact: brute force for small clouds, k-d tree otherwise.
std::vector<double> nearest_distances(std::span<const Point3d> queries, std::span<const Point3d> targets);

// std::nullopt when either prepared cloud is empty (as the official None).
std::optional<PointCloudMetrics> chamfer_and_f1(std::span<const Point3d> pred, std::span<const Point3d> gt,
                                                const PointCloudOptions& options = {});

}  // namespace longstream::eval
