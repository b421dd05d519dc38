#include "engine/tables/uv_pos_embed.hpp"

#include <cmath>
#include <stdexcept>

namespace longstream::tables {

std::vector<float> linspace_f32(double start, double end, size_t steps) {
  if (steps == 0) return {};
  const float first = float(start), last = float(end);
  if (steps == 1) return {first};
  const float step = (last - first) / float(steps - 1);
  std::vector<float> out(steps);
  const size_t halfway = steps / 2;
  for (size_t i = 0; i < steps; ++i)
    out[i] = i < halfway ? first + step * float(i) : last - step * float(steps - 1 - i);
  return out;
}

std::vector<float> uv_pos_embed(size_t channels, size_t rows, size_t cols, double aspect) {
  if (channels == 0 || channels % 4 != 0)
    throw std::invalid_argument("uv_pos_embed: channels must be a positive multiple of 4");
  if (rows == 0 || cols == 0) throw std::invalid_argument("uv_pos_embed: empty grid");
  if (!(aspect > 0) || !std::isfinite(aspect))
    throw std::invalid_argument("uv_pos_embed: aspect ratio must be positive and finite");
  // Grid spans as the official create_uv_grid computes them (Python doubles).
  const double diag = std::sqrt(aspect * aspect + 1.0);
  const double span_x = aspect / diag, span_y = 1.0 / diag;
  const double x_extent = span_x * double(cols - 1) / double(cols);
  const double y_extent = span_y * double(rows - 1) / double(rows);
  const std::vector<float> u = linspace_f32(-x_extent, x_extent, cols);
  const std::vector<float> v = linspace_f32(-y_extent, y_extent, rows);

  const size_t quarter = channels / 4;
  std::vector<double> omega(quarter);
  for (size_t k = 0; k < quarter; ++k) omega[k] = 1.0 / std::pow(100.0, double(k) / double(quarter));

  const size_t plane = rows * cols;
  std::vector<float> pe(channels * plane);
  for (size_t k = 0; k < quarter; ++k) {
    for (size_t y = 0; y < rows; ++y) {
      for (size_t x = 0; x < cols; ++x) {
        const size_t p = y * cols + x;
        const double au = double(u[x]) * omega[k];
        const double av = double(v[y]) * omega[k];
        pe[(0 * quarter + k) * plane + p] = float(std::sin(au));
        pe[(1 * quarter + k) * plane + p] = float(std::cos(au));
        pe[(2 * quarter + k) * plane + p] = float(std::sin(av));
        pe[(3 * quarter + k) * plane + p] = float(std::cos(av));
      }
    }
  }
  return pe;
}

std::vector<float> uv_pos_embed_scaled(size_t channels, size_t rows, size_t cols, double aspect,
                                       float ratio) {
  std::vector<float> pe = uv_pos_embed(channels, rows, cols, aspect);
  for (float& value : pe) value *= ratio;
  return pe;
}

}  // namespace longstream::tables
