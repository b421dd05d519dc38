#pragma once
// NumPy's `np.random.default_rng(seed)` (SeedSequence -> PCG64) and the parts of
// `Generator` the official code uses to subsample point clouds, reproduced bit for bit
// so that subsampled outputs select the same points in the same order:
// `choice(n, size=k, replace=False)` (shuffle=True). Written from NumPy 1.24's
// algorithms (SeedSequence mixing, PCG64 XSL-RR 128/64, buffered 32-bit draws, Lemire
// bounded integers, Floyd's algorithm or a tail shuffle).
#include <cstdint>
#include <vector>

namespace longstream::random {

class NumpyGenerator {
 public:
  explicit NumpyGenerator(uint64_t seed);  // np.random.default_rng(seed)

  uint64_t next_uint64();
  uint32_t next_uint32();  // NumPy's buffered half of a 64-bit draw
  // A uniform integer in [0, max] (NumPy's random_bounded_uint64, unmasked).
  uint64_t bounded(uint64_t max);
  // Generator.choice(n, size=k, replace=False): k distinct indices of [0, n), in
  // NumPy's order. Throws std::invalid_argument when k > n.
  std::vector<int64_t> choice_without_replacement(int64_t n, int64_t k);

 private:
  void shuffle_tail(int64_t n, int64_t first, int64_t* data);  // NumPy's _shuffle_int
  unsigned __int128 state_ = 0, inc_ = 0;
  bool has_uint32_ = false;
  uint32_t uinteger_ = 0;
};

}  // namespace longstream::random
