#include "engine/stream/kv_ring.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace longstream::stream {

std::pair<uint32_t, uint32_t> KvRingState::append(int64_t rows) {
  if (empty()) {
    if (rows > anchor_rows_) throw std::length_error("KV ring: frame larger than the anchor region");
    anchor_len_ = rows;
    return {0u, 0u};
  }
  if (len_ + rows > ring_rows_)
    throw std::length_error("KV cache full: " + std::to_string(tokens()) + " tokens cached, room for " +
                            std::to_string(anchor_rows_ + ring_rows_) +
                            " (enable --refresh, use window attention, or raise --max-cache-frames)");
  uint32_t tail = static_cast<uint32_t>((head_ + len_) % ring_rows_);
  len_ += rows;
  return {1u, tail};
}

std::vector<std::pair<uint32_t, uint32_t>> KvRingState::ranges() const {
  std::vector<std::pair<uint32_t, uint32_t>> r;
  if (anchor_len_) r.emplace_back(0u, static_cast<uint32_t>(anchor_len_));
  if (len_) {
    int64_t first = std::min(len_, ring_rows_ - head_);
    r.emplace_back(static_cast<uint32_t>(anchor_rows_ + head_), static_cast<uint32_t>(first));
    if (len_ > first) r.emplace_back(static_cast<uint32_t>(anchor_rows_), static_cast<uint32_t>(len_ - first));
  }
  return r;
}

void KvRingState::trim(int64_t threshold, int64_t keep_first, int64_t keep_last) {
  if (tokens() <= threshold) return;
  // The kept prefix lies in the anchor, the kept suffix in the ring (see docs/streaming.md).
  if (keep_first > anchor_len_ || keep_last > len_)
    throw std::logic_error("KV ring: trim keeps tokens outside the anchor/ring split");
  anchor_len_ = keep_first;
  head_ = (head_ + (len_ - keep_last)) % ring_rows_;
  len_ = keep_last;
}

void KvRingState::restore(const Occupancy& o) {
  const bool head_ok = ring_rows_ == 0 ? o.head == 0 : (o.head >= 0 && o.head < ring_rows_);
  if (o.anchor_len < 0 || o.anchor_len > anchor_rows_ || !head_ok || o.len < 0 || o.len > ring_rows_ ||
      (o.anchor_len == 0 && o.len > 0))
    throw std::invalid_argument("KV ring occupancy (anchor " + std::to_string(o.anchor_len) + ", head " +
                                std::to_string(o.head) + ", length " + std::to_string(o.len) +
                                ") does not fit rings of " + std::to_string(anchor_rows_) + " + " +
                                std::to_string(ring_rows_) + " rows");
  anchor_len_ = o.anchor_len;
  head_ = o.head;
  len_ = o.len;
}

void KvRingState::clear() {
  anchor_len_ = 0;
  head_ = 0;
  len_ = 0;
}

}  // namespace longstream::stream
