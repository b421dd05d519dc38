#pragma once
// Bringing ground-truth maps (depth, sky masks) onto the prediction's grid the way the
// official evaluation does (_prepare_map_for_eval, ../shared/golden/eval_dataset/README.md
// section 4.6): every step is a separate OpenCV INTER_NEAREST resize, because composing
// them into one resize picks different pixels.
#include <cstdint>
#include <stdexcept>
#include <vector>

namespace longstream::eval {

template <typename T>
struct Map2D {
  int height = 0, width = 0;
  std::vector<T> values;  // row-major, height * width
  T at(int y, int x) const { return values[size_t(y) * size_t(width) + size_t(x)]; }
};

struct GridSize {
  int height = 0, width = 0;
  bool operator==(const GridSize&) const = default;
};

// OpenCV's INTER_NEAREST (not _EXACT): source index min(floor(x * (1 / (dst / src))), src - 1),
// in double, per axis.
template <typename T>
Map2D<T> resize_nearest(const Map2D<T>& src, GridSize dst);

// The two official resize targets for a map of h x w and the model's long side `size`
// (crop off, size != 224): step 1, the long-edge resize with Python's round (half to
// even); step 2, the patch snap of step 1's result. Throws std::invalid_argument for
// size 224 (the official square path, not reproduced) and sizes that snap to nothing.
struct EvalGrid {
  GridSize long_edge, snapped;
};
EvalGrid official_eval_grid(int height, int width, int size, int patch_size = 14);

// Steps 1 and 2, then a third resize to `pred` when that differs from step 2's size.
template <typename T>
Map2D<T> prepare_map_for_eval(const Map2D<T>& map, int size, GridSize pred, int patch_size = 14);

}  // namespace longstream::eval
