#include "runtime/fragment_choice.hpp"

#include <algorithm>
#include <stdexcept>

namespace longstream::vk {
namespace {

uint64_t round_up(uint64_t v, uint64_t to) { return (v + to - 1) / to * to; }

// Tiles of one class for fragment f (the class's targets, in outputs per subgroup).
CoopmatGemmTiles tiles_of(GemmSizeClass size, FragmentShape f, uint32_t lanes, bool smallest = false) {
  CoopmatGemmTiles t;
  t.fragment = f;
  t.size = size;
  t.lanes = lanes;
  t.bk = std::max(32u, f.k);
  if (smallest) return t;  // one subgroup, one fragment
  const uint32_t rows = size == GemmSizeClass::Small ? 16 : 32;
  t.wm = std::max(1u, rows / f.m);
  t.wn = std::max(1u, 32 / f.n);
  t.sgm = size == GemmSizeClass::Small ? 1 : 2;
  t.sgn = size == GemmSizeClass::Large ? 4 : 2;
  return t;
}

bool fits(const DeviceCaps& caps, const CoopmatGemmTiles& t) {
  return t.shared_bytes() <= caps.max_shared_memory && t.invocations() <= caps.max_workgroup_invocations;
}

}  // namespace

FragmentShape choose_fragment_shape(std::span<const FragmentShape> shapes, uint64_t M, uint64_t N, uint64_t K) {
  if (shapes.empty()) throw std::logic_error("choose_fragment_shape: no fragment shapes");
  const FragmentShape* best = &shapes.front();
  auto padded = [&](const FragmentShape& s) { return round_up(M, s.m) * round_up(N, s.n) * round_up(K, s.k); };
  auto volume = [](const FragmentShape& s) { return uint64_t(s.m) * s.n * s.k; };
  for (const FragmentShape& s : shapes) {
    const uint64_t p = padded(s), b = padded(*best);
    if (p < b || (p == b && volume(s) > volume(*best))) best = &s;
  }
  return *best;
}

const char* gemm_size_class_name(GemmSizeClass c) {
  switch (c) {
    case GemmSizeClass::Small: return "small";
    case GemmSizeClass::Medium: return "medium";
    case GemmSizeClass::Large: break;
  }
  return "large";
}

uint32_t CoopmatGemmTiles::shared_bytes() const {
  const uint32_t bkp = bk + 8;  // linear_coopmat.comp's padded slice row
  return (bm() + bn()) * bkp * 2 + sgm * sgn * fragment.m * fragment.n * 4;
}

std::string CoopmatGemmTiles::describe() const {
  return std::to_string(fragment.m) + "x" + std::to_string(fragment.n) + "x" + std::to_string(fragment.k) + " " +
         gemm_size_class_name(size) + " " + std::to_string(sgm) + "x" + std::to_string(sgn) + "x(" + std::to_string(wm) +
         "x" + std::to_string(wn) + ") bk" + std::to_string(bk);
}

CoopmatGemmTiles choose_coopmat_gemm_tiles(const DeviceCaps& caps, std::span<const FragmentShape> shapes, uint64_t M,
                                           uint64_t N, uint64_t K) {
  const FragmentShape f = choose_fragment_shape(shapes, M, N, K);
  const uint32_t lanes = caps.subgroup_size;
  const GemmSizeClass asked = M <= 32 ? GemmSizeClass::Small : M <= 256 ? GemmSizeClass::Medium : GemmSizeClass::Large;
  for (GemmSizeClass c : {GemmSizeClass::Large, GemmSizeClass::Medium, GemmSizeClass::Small}) {
    if (c > asked) continue;
    const CoopmatGemmTiles t = tiles_of(c, f, lanes);
    if (fits(caps, t)) return t;
  }
  const CoopmatGemmTiles t = tiles_of(GemmSizeClass::Small, f, lanes, true);
  if (!fits(caps, t))
    throw std::invalid_argument("gemm=coopmat: one " + t.describe() + " subgroup needs " + std::to_string(t.shared_bytes()) +
                                " bytes of shared memory and " + std::to_string(t.invocations()) + " invocations, over " +
                                caps.name + "'s limits");
  return t;
}

}  // namespace longstream::vk
