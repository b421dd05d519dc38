#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "tests/reference/ops_reference.hpp"

namespace longstream::reference {

namespace {
void check_layout(size_t size, size_t rows, size_t cols, size_t group, const char* what) {
  if (group == 0 || cols % group != 0 || size != rows * cols)
    throw std::invalid_argument(std::string(what) + ": " + std::to_string(size) + " values are not " +
                                std::to_string(rows) + " rows of " + std::to_string(cols) + " in runs of " +
                                std::to_string(group));
}
}  // namespace

Int8Rows quantize_int8(View x, size_t rows, size_t cols, size_t group) {
  check_layout(x.size(), rows, cols, group, "quantize_int8");
  Int8Rows q{Tensor(x.size()), Tensor(rows * (cols / group))};
  for (size_t r = 0; r < rows; ++r)
    for (size_t g = 0; g < cols / group; ++g) {
      const float* run = x.data() + r * cols + g * group;
      float amax = 0.0f;
      for (size_t c = 0; c < group; ++c) amax = std::max(amax, std::fabs(run[c]));
      const float scale = amax / 127.0f, inv = scale > 0.0f ? 1.0f / scale : 0.0f;
      q.scales[r * (cols / group) + g] = scale;
      for (size_t c = 0; c < group; ++c)
        q.codes[r * cols + g * group + c] = std::clamp(std::nearbyint(run[c] * inv), -127.0f, 127.0f);
    }
  return q;
}

Tensor dequantize_int8(const Int8Rows& q, size_t rows, size_t cols, size_t group) {
  check_layout(q.codes.size(), rows, cols, group, "dequantize_int8");
  if (q.scales.size() != rows * (cols / group)) throw std::invalid_argument("dequantize_int8: scales of another shape");
  Tensor x(q.codes.size());
  for (size_t i = 0; i < x.size(); ++i) x[i] = q.codes[i] * q.scales[(i / cols) * (cols / group) + (i % cols) / group];
  return x;
}

}  // namespace longstream::reference
