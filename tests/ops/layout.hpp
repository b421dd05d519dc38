#pragma once
// CHW (reference) <-> HWC (device) layout conversion for feature-map tests.
#include <cstdint>
#include <vector>

namespace longstream::testing {

inline std::vector<float> chw_to_hwc(const std::vector<float>& x, int64_t C, int64_t H, int64_t W) {
  std::vector<float> y(x.size());
  for (int64_t c = 0; c < C; ++c)
    for (int64_t i = 0; i < H * W; ++i) y[size_t(i * C + c)] = x[size_t(c * H * W + i)];
  return y;
}

inline std::vector<float> hwc_to_chw(const std::vector<float>& x, int64_t C, int64_t H, int64_t W) {
  std::vector<float> y(x.size());
  for (int64_t c = 0; c < C; ++c)
    for (int64_t i = 0; i < H * W; ++i) y[size_t(c * H * W + i)] = x[size_t(i * C + c)];
  return y;
}

}  // namespace longstream::testing
