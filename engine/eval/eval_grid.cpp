#include "engine/eval/eval_grid.hpp"

#include <algorithm>
#include <cmath>
#include <string>

namespace longstream::eval {

namespace {

std::vector<int> nearest_indices(int src, int dst) {
  // OpenCV's resizeNN: ifx = 1 / (dst / src), sx = floor(x * ifx), clamped to src - 1.
  const double inv = 1.0 / (double(dst) / double(src));
  std::vector<int> idx(static_cast<size_t>(dst));
  for (int x = 0; x < dst; ++x) idx[size_t(x)] = std::min(int(std::floor(double(x) * inv)), src - 1);
  return idx;
}

}  // namespace

template <typename T>
Map2D<T> resize_nearest(const Map2D<T>& src, GridSize dst) {
  if (src.height <= 0 || src.width <= 0 || dst.height <= 0 || dst.width <= 0)
    throw std::invalid_argument("nearest resize of an empty map");
  if (src.height == dst.height && src.width == dst.width) return src;
  const auto ys = nearest_indices(src.height, dst.height), xs = nearest_indices(src.width, dst.width);
  Map2D<T> out{dst.height, dst.width, std::vector<T>(size_t(dst.height) * size_t(dst.width))};
  for (int y = 0; y < dst.height; ++y)
    for (int x = 0; x < dst.width; ++x)
      out.values[size_t(y) * size_t(dst.width) + size_t(x)] = src.at(ys[size_t(y)], xs[size_t(x)]);
  return out;
}

EvalGrid official_eval_grid(int height, int width, int size, int patch_size) {
  if (height <= 0 || width <= 0) throw std::invalid_argument("map of size 0");
  if (size == 224)
    throw std::invalid_argument("--size 224 takes the official square-crop path, which is not reproduced");
  if (size <= 0 || patch_size <= 0) throw std::invalid_argument("--size must be > 0");
  EvalGrid g;
  // Python: scale = size / max(h, w); (int(round(w * scale)), int(round(h * scale))).
  // std::nearbyint in the default mode rounds half to even, as Python's round.
  const double scale = double(size) / double(std::max(height, width));
  g.long_edge = {int(std::nearbyint(double(height) * scale)), int(std::nearbyint(double(width) * scale))};
  const int cx = g.long_edge.width / 2, cy = g.long_edge.height / 2;
  const int halfw = ((2 * cx) / patch_size) * patch_size / 2;
  int halfh = ((2 * cy) / patch_size) * patch_size / 2;
  if (g.long_edge.width == g.long_edge.height) halfh = int(3.0 * halfw / 4.0);
  g.snapped = {2 * halfh, 2 * halfw};
  if (g.long_edge.height <= 0 || g.long_edge.width <= 0 || g.snapped.height <= 0 || g.snapped.width <= 0)
    throw std::invalid_argument("a " + std::to_string(height) + "x" + std::to_string(width) +
                                " map has no evaluation grid at size " + std::to_string(size));
  return g;
}

template <typename T>
Map2D<T> prepare_map_for_eval(const Map2D<T>& map, int size, GridSize pred, int patch_size) {
  const EvalGrid g = official_eval_grid(map.height, map.width, size, patch_size);
  Map2D<T> out = resize_nearest(resize_nearest(map, g.long_edge), g.snapped);
  if (!(g.snapped == pred)) out = resize_nearest(out, pred);
  return out;
}

template Map2D<float> resize_nearest(const Map2D<float>&, GridSize);
template Map2D<uint8_t> resize_nearest(const Map2D<uint8_t>&, GridSize);
template Map2D<float> prepare_map_for_eval(const Map2D<float>&, int, GridSize, int);
template Map2D<uint8_t> prepare_map_for_eval(const Map2D<uint8_t>&, int, GridSize, int);

}  // namespace longstream::eval
