#include "engine/random/numpy_generator.hpp"

#include <array>
#include <stdexcept>
#include <string>
#include <unordered_map>
#include <algorithm>

namespace longstream::random {

namespace {

using u128 = unsigned __int128;

// SeedSequence(seed).generate_state(4, uint64): O'Neill's seed_seq_fe hash mixing over a
// pool of 4 words, as NumPy implements it.
std::array<uint64_t, 2 * 2> seed_sequence_state(uint64_t seed) {
  constexpr uint32_t kInitA = 0x43b0d7e5, kMultA = 0x931e8875, kInitB = 0x8b51f9dd, kMultB = 0x58f38ded;
  constexpr uint32_t kMixMultL = 0xca01f9dd, kMixMultR = 0x4973f715;
  constexpr int kXShift = 16, kPool = 4;
  std::vector<uint32_t> entropy;  // the integer as little-endian 32-bit words ([0] for 0)
  for (uint64_t v = seed; v != 0; v >>= 32) entropy.push_back(uint32_t(v));
  if (entropy.empty()) entropy.push_back(0);

  uint32_t hash_const = kInitA;
  auto hashmix = [&](uint32_t value) {
    value ^= hash_const;
    hash_const *= kMultA;
    value *= hash_const;
    value ^= value >> kXShift;
    return value;
  };
  auto mix = [](uint32_t x, uint32_t y) {
    uint32_t r = kMixMultL * x - kMixMultR * y;
    return r ^ (r >> kXShift);
  };
  std::array<uint32_t, kPool> pool{};
  for (int i = 0; i < kPool; ++i) pool[size_t(i)] = hashmix(size_t(i) < entropy.size() ? entropy[size_t(i)] : 0);
  for (int src = 0; src < kPool; ++src)
    for (int dst = 0; dst < kPool; ++dst)
      if (src != dst) pool[size_t(dst)] = mix(pool[size_t(dst)], hashmix(pool[size_t(src)]));
  for (size_t src = kPool; src < entropy.size(); ++src)
    for (int dst = 0; dst < kPool; ++dst) pool[size_t(dst)] = mix(pool[size_t(dst)], hashmix(entropy[src]));

  uint32_t hash_b = kInitB;
  std::array<uint32_t, 8> words{};
  for (size_t i = 0; i < words.size(); ++i) {
    uint32_t v = pool[i % kPool];
    v ^= hash_b;
    hash_b *= kMultB;
    v *= hash_b;
    v ^= v >> kXShift;
    words[i] = v;
  }
  std::array<uint64_t, 4> out{};
  for (size_t i = 0; i < out.size(); ++i) out[i] = uint64_t(words[2 * i]) | (uint64_t(words[2 * i + 1]) << 32);
  return out;
}

constexpr u128 kMultiplier = (u128(0x2360ed051fc65da4ull) << 64) | 0x4385df649fccf645ull;

}  // namespace

NumpyGenerator::NumpyGenerator(uint64_t seed) {
  const auto s = seed_sequence_state(seed);
  const u128 initstate = (u128(s[0]) << 64) | s[1], initseq = (u128(s[2]) << 64) | s[3];
  // pcg_setseq_128_srandom_r
  state_ = 0;
  inc_ = (initseq << 1) | 1;
  state_ = state_ * kMultiplier + inc_;
  state_ += initstate;
  state_ = state_ * kMultiplier + inc_;
}

uint64_t NumpyGenerator::next_uint64() {
  state_ = state_ * kMultiplier + inc_;
  const uint64_t x = uint64_t(state_ >> 64) ^ uint64_t(state_);
  const unsigned rot = unsigned(state_ >> 122);
  return (x >> rot) | (x << ((64 - rot) & 63));
}

uint32_t NumpyGenerator::next_uint32() {
  if (has_uint32_) {
    has_uint32_ = false;
    return uinteger_;
  }
  const uint64_t next = next_uint64();
  has_uint32_ = true;
  uinteger_ = uint32_t(next >> 32);
  return uint32_t(next);
}

uint64_t NumpyGenerator::bounded(uint64_t max) {
  if (max == 0) return 0;
  if (max <= 0xffffffffull) {
    if (max == 0xffffffffull) return next_uint32();
    // Lemire's method on 32-bit draws.
    const uint32_t excl = uint32_t(max) + 1;
    uint64_t m = uint64_t(next_uint32()) * excl;
    uint32_t leftover = uint32_t(m);
    if (leftover < excl) {
      const uint32_t threshold = (0xffffffffu - uint32_t(max)) % excl;
      while (leftover < threshold) {
        m = uint64_t(next_uint32()) * excl;
        leftover = uint32_t(m);
      }
    }
    return m >> 32;
  }
  if (max == ~0ull) return next_uint64();
  // Lemire's method on 64-bit draws.
  const uint64_t excl = max + 1;
  u128 m = u128(next_uint64()) * excl;
  uint64_t leftover = uint64_t(m);
  if (leftover < excl) {
    const uint64_t threshold = (~0ull - max) % excl;
    while (leftover < threshold) {
      m = u128(next_uint64()) * excl;
      leftover = uint64_t(m);
    }
  }
  return uint64_t(m >> 64);
}

void NumpyGenerator::shuffle_tail(int64_t n, int64_t first, int64_t* data) {
  for (int64_t i = n - 1; i >= first; --i) {
    const int64_t j = int64_t(bounded(uint64_t(i)));
    std::swap(data[j], data[i]);
  }
}

std::vector<int64_t> NumpyGenerator::choice_without_replacement(int64_t n, int64_t k) {
  if (n < 0 || k < 0 || k > n)
    throw std::invalid_argument("choice: cannot take " + std::to_string(k) + " of " + std::to_string(n) + " without replacement");
  if (n > 10000 && k > n / 50) {
    // Tail shuffle: the last k slots of a partial Fisher-Yates over [0, n).
    const int64_t first = std::max<int64_t>(n - k, 1);
    if (n <= 4 * k) {
      std::vector<int64_t> idx(static_cast<size_t>(n));
      for (int64_t i = 0; i < n; ++i) idx[size_t(i)] = i;
      shuffle_tail(n, first, idx.data());
      return {idx.end() - k, idx.end()};
    }
    // The same swaps on a sparse array (untouched slot p holds p): O(k) memory for a
    // cloud of any size.
    std::unordered_map<int64_t, int64_t> moved;
    moved.reserve(size_t(2 * k));
    auto at = [&](int64_t p) {
      auto it = moved.find(p);
      return it == moved.end() ? p : it->second;
    };
    for (int64_t i = n - 1; i >= first; --i) {
      const int64_t j = int64_t(bounded(uint64_t(i)));
      const int64_t vi = at(i), vj = at(j);
      moved[j] = vi;
      moved[i] = vj;
    }
    std::vector<int64_t> idx(static_cast<size_t>(k));
    for (int64_t i = 0; i < k; ++i) idx[size_t(i)] = at(n - k + i);
    return idx;
  }
  // Floyd's algorithm with an open-addressing set, then a shuffle.
  std::vector<int64_t> idx(static_cast<size_t>(k));
  uint64_t mask = uint64_t(1.2 * double(k));
  for (int s = 1; s <= 32; s <<= 1) mask |= mask >> s;
  constexpr uint64_t kEmpty = ~0ull;
  std::vector<uint64_t> set(mask + 1, kEmpty);
  for (int64_t j = n - k; j < n; ++j) {
    const uint64_t val = bounded(uint64_t(j));
    uint64_t loc = val & mask;
    while (set[loc] != kEmpty && set[loc] != val) loc = (loc + 1) & mask;
    if (set[loc] == kEmpty) {
      set[loc] = val;
      idx[size_t(j - n + k)] = int64_t(val);
    } else {  // val was taken: take j instead
      loc = uint64_t(j) & mask;
      while (set[loc] != kEmpty) loc = (loc + 1) & mask;
      set[loc] = uint64_t(j);
      idx[size_t(j - n + k)] = j;
    }
  }
  shuffle_tail(k, 1, idx.data());
  return idx;
}

}  // namespace longstream::random
