#include "engine/eval/kd_tree.hpp"

#include <algorithm>
#include <limits>
#include <stdexcept>

namespace longstream::eval {

namespace {
constexpr uint32_t kLeafSize = 12;

double squared_distance(const std::array<double, 3>& a, const std::array<double, 3>& b) {
  const double dx = a[0] - b[0], dy = a[1] - b[1], dz = a[2] - b[2];
  return dx * dx + dy * dy + dz * dz;
}
}  // namespace

KdTree3::KdTree3(std::span<const std::array<double, 3>> points) : points_(points.begin(), points.end()) {
  if (points_.size() >= std::numeric_limits<uint32_t>::max())
    throw std::invalid_argument("k-d tree: too many points");
  nodes_.reserve(2 * (points_.size() / kLeafSize + 1));
  if (!points_.empty()) build(0, uint32_t(points_.size()));
}

int32_t KdTree3::build(uint32_t begin, uint32_t end) {
  const int32_t id = int32_t(nodes_.size());
  nodes_.push_back({});
  Node node;
  node.begin = begin;
  node.end = end;
  if (end - begin > kLeafSize) {
    std::array<double, 3> lo = points_[begin], hi = points_[begin];
    for (uint32_t i = begin; i < end; ++i)
      for (int k = 0; k < 3; ++k) {
        lo[k] = std::min(lo[k], points_[i][k]);
        hi[k] = std::max(hi[k], points_[i][k]);
      }
    int axis = 0;
    for (int k = 1; k < 3; ++k)
      if (hi[k] - lo[k] > hi[axis] - lo[axis]) axis = k;
    if (hi[axis] > lo[axis]) {
      const uint32_t mid = begin + (end - begin) / 2;
      std::nth_element(points_.begin() + begin, points_.begin() + mid, points_.begin() + end,
                       [axis](const auto& a, const auto& b) { return a[axis] < b[axis]; });
      node.axis = axis;
      node.split = points_[mid][axis];  // left: <= split, right: >= split
      const int32_t left = build(begin, mid);
      const int32_t right = build(mid, end);
      node.left = left;
      node.right = right;
    }
  }
  nodes_[id] = node;
  return id;
}

void KdTree3::search(int32_t id, const std::array<double, 3>& q, double& best) const {
  const Node& node = nodes_[id];
  if (node.left < 0) {
    for (uint32_t i = node.begin; i < node.end; ++i) best = std::min(best, squared_distance(points_[i], q));
    return;
  }
  const double diff = q[node.axis] - node.split;
  const int32_t near = diff <= 0 ? node.left : node.right;
  const int32_t far = diff <= 0 ? node.right : node.left;
  search(near, q, best);
  if (diff * diff <= best) search(far, q, best);
}

double KdTree3::nearest_squared(const std::array<double, 3>& q) const {
  if (points_.empty()) throw std::logic_error("k-d tree: nearest neighbour in an empty tree");
  double best = std::numeric_limits<double>::infinity();
  search(0, q, best);
  return best;
}

}  // namespace longstream::eval
