#pragma once
// Static 3D k-d tree for exact nearest-neighbour distances (the role of SciPy's
// cKDTree in the official point-cloud metrics).
#include <array>
#include <cstdint>
#include <span>
#include <vector>

namespace longstream::eval {

class KdTree3 {
 public:
  explicit KdTree3(std::span<const std::array<double, 3>> points);

  // Squared Euclidean distance to the nearest point (sum of squared coordinate
  // differences in x, y, z order). The tree must not be empty.
  double nearest_squared(const std::array<double, 3>& query) const;
  size_t size() const { return points_.size(); }

 private:
  struct Node {
    int32_t left = -1, right = -1;  // children, -1 for a leaf
    uint32_t begin = 0, end = 0;    // leaf range in points_
    int axis = 0;
    double split = 0;
  };
  int32_t build(uint32_t begin, uint32_t end);
  void search(int32_t node, const std::array<double, 3>& q, double& best) const;

  std::vector<std::array<double, 3>> points_;  // reordered copy
  std::vector<Node> nodes_;
};

}  // namespace longstream::eval
