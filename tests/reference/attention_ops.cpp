// Multi-head attention with frame masks and KV-ring key ranges.
#include <algorithm>
#include <cmath>
#include <limits>

#include "tests/reference/ops_reference.hpp"
#include "tests/reference/size_checks.hpp"

namespace longstream::reference {

using detail::require;
using detail::require_size;

bool key_visible(const AttentionMask& mask, size_t query_row, size_t logical_key) {
  const size_t p = mask.tokens_per_frame;
  const size_t key_frame = logical_key / p;
  switch (mask.kind) {
    case MaskKind::none:
      return true;
    case MaskKind::block_causal:
      return key_frame <= mask.query_frame_offset + query_row / p;
    case MaskKind::sliding_window: {
      const size_t i = mask.query_frame_offset + query_row / p;
      if (key_frame > i) return false;
      if (key_frame == 0) return true;  // frame 0 is the anchor
      const size_t first_recent = i + 1 > mask.window ? i + 1 - mask.window : 1;  // max(1, i−W+1)
      return key_frame >= first_recent;
    }
    case MaskKind::frame_table: {
      const size_t row = query_row / p;
      if (key_frame >= mask.table_key_frames) return false;
      const size_t index = row * mask.table_key_frames + key_frame;
      return index < mask.visible.size() && mask.visible[index] != 0;
    }
  }
  return false;
}

namespace {

void check_mask(const AttentionMask& mask, size_t query_tokens) {
  require(mask.tokens_per_frame > 0, "attention", "tokens_per_frame must be positive");
  if (mask.kind == MaskKind::sliding_window)
    require(mask.window > 0, "attention", "sliding window needs window >= 1");
  if (mask.kind == MaskKind::frame_table) {
    const size_t rows = (query_tokens + mask.tokens_per_frame - 1) / mask.tokens_per_frame;
    require(mask.visible.size() == rows * mask.table_key_frames, "attention",
            "visibility table must be [query frames x table_key_frames]");
  }
}

}  // namespace

Tensor attention(View q, View k, View v, size_t query_tokens, size_t kv_rows, size_t heads,
                 size_t head_dim, double scale, const AttentionMask& mask,
                 std::span<const KeyRange> key_ranges) {
  const size_t row = heads * head_dim;
  require_size(q.size(), query_tokens * row, "attention", "q");
  require_size(k.size(), kv_rows * row, "attention", "k");
  require_size(v.size(), kv_rows * row, "attention", "v");
  check_mask(mask, query_tokens);

  // Logical key n -> buffer row.
  std::vector<size_t> key_rows;
  if (key_ranges.empty()) {
    for (size_t n = 0; n < kv_rows; ++n) key_rows.push_back(n);
  } else {
    for (const KeyRange& r : key_ranges) {
      require(r.offset + r.length <= kv_rows, "attention", "key range outside the K/V buffer");
      for (size_t n = 0; n < r.length; ++n) key_rows.push_back(r.offset + n);
    }
  }

  Tensor out(q.size(), 0.0f);
  std::vector<double> scores(key_rows.size());
  std::vector<double> acc(head_dim);
  for (size_t t = 0; t < query_tokens; ++t) {
    for (size_t h = 0; h < heads; ++h) {
      const float* qv = &q[t * row + h * head_dim];
      double max_score = -std::numeric_limits<double>::infinity();
      for (size_t n = 0; n < key_rows.size(); ++n) {
        if (!key_visible(mask, t, n)) {
          scores[n] = -std::numeric_limits<double>::infinity();
          continue;
        }
        const float* kv = &k[key_rows[n] * row + h * head_dim];
        double dot = 0;
        for (size_t c = 0; c < head_dim; ++c) dot += double(qv[c]) * kv[c];
        scores[n] = dot * scale;
        max_score = std::max(max_score, scores[n]);
      }
      // All keys masked: the output row stays zero (no NaN from 0/0).
      if (max_score == -std::numeric_limits<double>::infinity()) continue;
      std::fill(acc.begin(), acc.end(), 0.0);
      double denom = 0;
      for (size_t n = 0; n < key_rows.size(); ++n) {
        if (scores[n] == -std::numeric_limits<double>::infinity()) continue;
        const double p = std::exp(scores[n] - max_score);
        denom += p;
        const float* vv = &v[key_rows[n] * row + h * head_dim];
        for (size_t c = 0; c < head_dim; ++c) acc[c] += p * vv[c];
      }
      float* o = &out[t * row + h * head_dim];
      for (size_t c = 0; c < head_dim; ++c) o[c] = float(acc[c] / denom);
    }
  }
  return out;
}

}  // namespace longstream::reference
