#pragma once
// Symmetric per-row int8 quantisation (issue 31: int8 weights, one scale per output
// channel): w[r][c] ~ codes[r][c] * scales[r] with scales[r] = max |w[r][.]| / 127 (1 for an
// all-zero row) and codes = round-to-nearest(w / scale), so |w - code * scale| <= scale / 2.
// Header-only and here for the reason float16.hpp is: the device tensors (graph) and the
// weight conversion (engine host) must produce the same codes.
#include <cmath>
#include <cstdint>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

namespace longstream::numeric {

struct Int8Rows {
  std::vector<int8_t> codes;  // rows x cols, row-major
  std::vector<float> scales;  // rows
};

// Codes of `values` for given row scales (so stored codes * scales give the codes back).
inline Int8Rows quantize_rows_with(std::span<const float> values, std::vector<float> scales) {
  if (scales.empty() || values.size() % scales.size() != 0)
    throw std::invalid_argument("quantize_rows: " + std::to_string(values.size()) + " values are not " +
                                std::to_string(scales.size()) + " whole rows");
  const size_t cols = values.size() / scales.size();
  Int8Rows q{std::vector<int8_t>(values.size()), std::move(scales)};
  for (size_t i = 0; i < values.size(); ++i) {
    const float code = std::nearbyint(values[i] / q.scales[i / cols]);
    q.codes[i] = static_cast<int8_t>(std::fmax(-127.0f, std::fmin(127.0f, code)));
  }
  return q;
}

inline Int8Rows quantize_rows(std::span<const float> values, int64_t rows) {
  if (rows <= 0 || values.size() % static_cast<size_t>(rows) != 0)
    throw std::invalid_argument("quantize_rows: " + std::to_string(values.size()) + " values are not " +
                                std::to_string(rows) + " whole rows");
  const size_t cols = values.size() / static_cast<size_t>(rows);
  std::vector<float> scales(static_cast<size_t>(rows));
  for (size_t r = 0; r < scales.size(); ++r) {
    float peak = 0.0f;
    for (size_t c = 0; c < cols; ++c) peak = std::fmax(peak, std::fabs(values[r * cols + c]));
    scales[r] = peak > 0.0f ? peak / 127.0f : 1.0f;
  }
  return quantize_rows_with(values, std::move(scales));
}

inline std::vector<float> dequantize_rows(const Int8Rows& q) {
  if (q.scales.empty() || q.codes.size() % q.scales.size() != 0)
    throw std::invalid_argument("dequantize_rows: codes are not whole rows of the scales");
  const size_t cols = q.codes.size() / q.scales.size();
  std::vector<float> out(q.codes.size());
  for (size_t i = 0; i < out.size(); ++i) out[i] = float(q.codes[i]) * q.scales[i / cols];
  return out;
}

}  // namespace longstream::numeric
