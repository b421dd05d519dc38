#include "cli/viewer/scene.hpp"

#include <algorithm>
#include <cstring>
#include <thread>

#include "engine/random/numpy_generator.hpp"

namespace longstream::cli::viewer {

const char* branch_name(Branch b) { return b == Branch::PointHead ? "point_head" : "dpt_unproj"; }

uint64_t Scene::wait_for_change(uint64_t seen, std::chrono::milliseconds timeout) const {
  if (version() == seen) std::this_thread::sleep_for(timeout);
  return version();
}

void reduce_to_budget(PointSet& set, size_t budget, uint64_t seed) {
  const size_t n = set.size();
  if (n <= budget) return;
  auto idx = random::NumpyGenerator(seed).choice_without_replacement(int64_t(n), int64_t(budget));
  std::sort(idx.begin(), idx.end());  // keep the frames' order
  PointSet out;
  out.matched = set.matched;
  out.xyz.reserve(budget * 3);
  out.rgb.reserve(budget * 3);
  for (int64_t i : idx) {
    out.xyz.insert(out.xyz.end(), &set.xyz[3 * size_t(i)], &set.xyz[3 * size_t(i)] + 3);
    out.rgb.insert(out.rgb.end(), &set.rgb[3 * size_t(i)], &set.rgb[3 * size_t(i)] + 3);
  }
  set = std::move(out);
}

std::string encode_points(const PointSet& set) {
  const uint32_t n = uint32_t(set.size());
  const size_t rgb_bytes = (size_t(n) * 3 + 3) / 4 * 4;
  std::string body(16 + size_t(n) * 12 + rgb_bytes, '\0');
  const uint32_t head[4] = {0, n, uint32_t(set.matched), 0};
  std::memcpy(body.data(), head, sizeof head);  // little-endian hosts only (x86-64, arm64)
  std::memcpy(body.data(), "LSP1", 4);
  std::memcpy(body.data() + 16, set.xyz.data(), size_t(n) * 12);
  std::memcpy(body.data() + 16 + size_t(n) * 12, set.rgb.data(), size_t(n) * 3);
  return body;
}

}  // namespace longstream::cli::viewer
