// NumpyGenerator against NumPy 1.24 (Debian 12's python3-numpy): the expected values
// below were printed by np.random.default_rng(seed) (bit_generator.random_raw, and
// choice(n, size=k, replace=False) with its FNV-1a hash over the indices in order),
// covering both choice algorithms (Floyd + shuffle, and the tail shuffle for
// k > n / 50 with n > 10000), 64-bit bounded draws (n > 2^32) and a multi-word seed.
#include <gtest/gtest.h>

#include <stdexcept>
#include <vector>

#include "engine/random/numpy_generator.hpp"

namespace longstream::random {
namespace {

uint64_t fnv1a(const std::vector<int64_t>& v) {
  uint64_t h = 1469598103934665603ull;
  for (int64_t x : v) {
    h ^= uint64_t(x);
    h *= 1099511628211ull;
  }
  return h;
}

TEST(NumpyGenerator, RawDrawsMatchPcg64FromSeedSequence) {
  NumpyGenerator g(0);
  EXPECT_EQ(g.next_uint64(), 11749869230777074271ull);
  EXPECT_EQ(g.next_uint64(), 4976686463289251617ull);
  EXPECT_EQ(g.next_uint64(), 755828109848996024ull);
  NumpyGenerator big((1ull << 40) + 3);  // a two-word seed
  EXPECT_EQ(big.next_uint64(), 14271435802380633900ull);
  EXPECT_EQ(big.next_uint64(), 18370326226487632705ull);
}

TEST(NumpyGenerator, SmallChoicesMatchNumpy) {
  EXPECT_EQ(NumpyGenerator(0).choice_without_replacement(10, 3), (std::vector<int64_t>{5, 9, 6}));
  EXPECT_EQ(NumpyGenerator(1).choice_without_replacement(10, 10), (std::vector<int64_t>{0, 2, 8, 5, 6, 4, 1, 9, 7, 3}));
  EXPECT_TRUE(NumpyGenerator(3).choice_without_replacement(5, 0).empty());
  EXPECT_EQ(NumpyGenerator(12).choice_without_replacement(1, 1), (std::vector<int64_t>{0}));
}

struct ChoiceCase {
  uint64_t seed;
  int64_t n, k;
  int64_t first, middle, last;
  uint64_t hash;
};

TEST(NumpyGenerator, LargeChoicesMatchNumpy) {
  const ChoiceCase cases[] = {
      {5, 20000, 1000, 10974, 18134, 13415, 9795827151115268917ull},           // Floyd
      {9, 10001, 300, 3603, 5967, 4215, 16779479199804342887ull},              // Floyd, just over 10000
      {0, 300000, 200000, 21254, 113711, 255187, 12511506641245040075ull},     // tail shuffle
      {1, 80000, 80000, 74471, 2920, 37855, 11207362643115113261ull},          // tail shuffle, all
      {42, 1000000, 21000, 51139, 813241, 89250, 3961013635263652569ull},      // tail shuffle, sparse
      {2, (1ll << 33) + 5, 50, 6258287243, 2971779480, 4045085105, 6100207542318898374ull},  // 64-bit draws
  };
  for (const auto& c : cases) {
    auto v = NumpyGenerator(c.seed).choice_without_replacement(c.n, c.k);
    ASSERT_EQ(int64_t(v.size()), c.k);
    EXPECT_EQ(v.front(), c.first) << c.n << " " << c.k;
    EXPECT_EQ(v[v.size() / 2], c.middle) << c.n << " " << c.k;
    EXPECT_EQ(v.back(), c.last) << c.n << " " << c.k;
    EXPECT_EQ(fnv1a(v), c.hash) << c.n << " " << c.k;
  }
}

TEST(NumpyGenerator, TakingMoreThanThereIsIsAnError) {
  EXPECT_THROW(NumpyGenerator(0).choice_without_replacement(3, 4), std::invalid_argument);
}

}  // namespace
}  // namespace longstream::random
