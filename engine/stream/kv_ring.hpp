#pragma once
// A KV cache ring in device memory: an anchor region for the first frame of a segment
// and a ring of recent tokens. Appending writes at the tail, trimming moves the head,
// nothing is ever copied. The host keeps the occupancy; kernels read it per run through
// a key table (anchor range + up to two ring pieces) and an append slot.
#include <cstdint>
#include <utility>
#include <vector>

namespace longstream::stream {

class KvRingState {
 public:
  KvRingState() = default;
  KvRingState(int64_t anchor_rows, int64_t ring_rows) : anchor_rows_(anchor_rows), ring_rows_(ring_rows) {}

  int64_t anchor_rows() const { return anchor_rows_; }
  int64_t ring_rows() const { return ring_rows_; }
  int64_t tokens() const { return anchor_len_ + len_; }  // cached tokens (keys)
  bool empty() const { return tokens() == 0; }

  // Where the next `rows` tokens go: {0, 0} for the anchor (empty cache), {1, tail}
  // for the ring. Throws std::length_error when the ring would overflow.
  std::pair<uint32_t, uint32_t> append(int64_t rows);
  // Key table ranges (row offsets into the ring tensor) in logical (temporal) order.
  std::vector<std::pair<uint32_t, uint32_t>> ranges() const;
  // Keeps the first `keep_first` tokens and the last `keep_last` tokens when more than
  // `threshold` are cached (the official window trimming, token-granular).
  void trim(int64_t threshold, int64_t keep_first, int64_t keep_last);
  void clear();

  // The occupancy, for checkpoints; restore() throws std::invalid_argument for one
  // these capacities cannot hold.
  struct Occupancy {
    int64_t anchor_len = 0, head = 0, len = 0;
  };
  Occupancy occupancy() const { return {anchor_len_, head_, len_}; }
  void restore(const Occupancy& o);

 private:
  int64_t anchor_rows_ = 0, ring_rows_ = 0;
  int64_t anchor_len_ = 0;   // valid rows of the anchor region
  int64_t head_ = 0, len_ = 0;  // ring occupancy
};

}  // namespace longstream::stream
