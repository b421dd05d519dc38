#include "engine/tables/rope_tables.hpp"

#include <cmath>
#include <stdexcept>

namespace longstream::tables {

float rope_inv_freq(size_t k, size_t half, float freq) {
  const float exponent = float(2 * k) / float(half);
  const float power = float(std::pow(double(freq), double(exponent)));
  return 1.0f / power;
}

RopeTables rope_tables(size_t max_pos, size_t head_dim, float freq) {
  if (head_dim == 0 || head_dim % 4 != 0)
    throw std::invalid_argument("rope_tables: head_dim must be a positive multiple of 4");
  RopeTables t;
  t.positions = max_pos + 1;
  t.frequencies = head_dim / 4;
  for (size_t k = 0; k < t.frequencies; ++k) t.inv_freq.push_back(rope_inv_freq(k, head_dim / 2, freq));
  t.cos.resize(t.positions * t.frequencies);
  t.sin.resize(t.positions * t.frequencies);
  for (size_t p = 0; p < t.positions; ++p) {
    for (size_t k = 0; k < t.frequencies; ++k) {
      const float angle = float(p) * t.inv_freq[k];
      t.cos[p * t.frequencies + k] = float(std::cos(double(angle)));
      t.sin[p * t.frequencies + k] = float(std::sin(double(angle)));
    }
  }
  return t;
}

std::vector<int32_t> rope_positions(size_t patch_rows, size_t patch_cols, size_t special_tokens) {
  std::vector<int32_t> pos(2 * special_tokens, 0);
  for (size_t r = 0; r < patch_rows; ++r) {
    for (size_t c = 0; c < patch_cols; ++c) {
      pos.push_back(int32_t(r + 1));
      pos.push_back(int32_t(c + 1));
    }
  }
  return pos;
}

}  // namespace longstream::tables
