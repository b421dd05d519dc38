// The per-problem choice of fragment shape and GEMM tiles (runtime/fragment_choice.hpp) with
// fake device capabilities: NVIDIA-like (16x16x16 and 16x8x16 at subgroup 32), AMD-like
// (16x16x16 at subgroup 32 or 64), Intel-like (8x16x16 at subgroup 8 or 16).
#include <gtest/gtest.h>

#include <stdexcept>
#include <vector>

#include "runtime/fragment_choice.hpp"

namespace longstream::vk {
namespace {

using Shapes = std::vector<FragmentShape>;

DeviceCaps gpu(const char* name, uint32_t subgroup) {
  DeviceCaps c;
  c.name = name;
  c.subgroup_size = c.min_subgroup_size = c.max_subgroup_size = subgroup;
  c.max_shared_memory = 48 * 1024;
  c.max_workgroup_invocations = 1024;
  return c;
}

const Shapes kNvidia{{16, 16, 16}, {16, 8, 16}};
const Shapes kAmd{{16, 16, 16}};
const Shapes kIntel{{8, 16, 16}};

TEST(FragmentChoice, LeastPaddingPicksTheShapePerProblem) {
  // Sides that both shapes divide: the larger fragment (fewer multiply-accumulates).
  EXPECT_EQ(choose_fragment_shape(kNvidia, 1024, 768, 768), (FragmentShape{16, 16, 16}));
  EXPECT_EQ(choose_fragment_shape(Shapes{{16, 8, 16}, {16, 16, 16}}, 64, 64, 64), (FragmentShape{16, 16, 16}));
  // N = 8 or 24 pads to 16 or 32 with n = 16, not at all with n = 8.
  EXPECT_EQ(choose_fragment_shape(kNvidia, 1024, 8, 64), (FragmentShape{16, 8, 16}));
  EXPECT_EQ(choose_fragment_shape(kNvidia, 1024, 24, 64), (FragmentShape{16, 8, 16}));
  // One shape: it, whatever the problem.
  EXPECT_EQ(choose_fragment_shape(kIntel, 1, 1, 1), (FragmentShape{8, 16, 16}));
  EXPECT_EQ(choose_fragment_shape(kAmd, 3, 5, 7), (FragmentShape{16, 16, 16}));
  // M = 8 rows: 8x16x16 pads nothing where 16x16x16 pads M twice over.
  EXPECT_EQ(choose_fragment_shape(Shapes{{16, 16, 16}, {8, 16, 16}}, 8, 64, 64), (FragmentShape{8, 16, 16}));
  EXPECT_THROW(choose_fragment_shape(Shapes{}, 1, 1, 1), std::logic_error);
}

TEST(FragmentChoice, GemmTilesFollowTheSizeClassOfM) {
  const DeviceCaps nvidia = gpu("NVIDIA-like", 32);
  const CoopmatGemmTiles small = choose_coopmat_gemm_tiles(nvidia, kNvidia, 16, 768, 768);
  EXPECT_EQ(small.size, GemmSizeClass::Small);
  EXPECT_EQ(small.bm(), 16u);
  EXPECT_EQ(small.bn(), 64u);
  EXPECT_EQ(small.invocations(), 64u);
  const CoopmatGemmTiles medium = choose_coopmat_gemm_tiles(nvidia, kNvidia, 200, 768, 768);
  EXPECT_EQ(medium.size, GemmSizeClass::Medium);
  EXPECT_EQ(medium.bm(), 64u);
  EXPECT_EQ(medium.bn(), 64u);
  const CoopmatGemmTiles large = choose_coopmat_gemm_tiles(nvidia, kNvidia, 4096, 768, 768);
  EXPECT_EQ(large.size, GemmSizeClass::Large);
  EXPECT_EQ(large.bm(), 64u);
  EXPECT_EQ(large.bn(), 128u);
  EXPECT_EQ(large.invocations(), 256u);
  EXPECT_EQ(large.describe(), "16x16x16 large 2x4x(2x2) bk32");
  EXPECT_LE(large.shared_bytes(), nvidia.max_shared_memory);
  // The fragment chosen per problem goes with the tiles (N = 8: 16x8x16).
  EXPECT_EQ(choose_coopmat_gemm_tiles(nvidia, kNvidia, 4096, 8, 768).fragment, (FragmentShape{16, 8, 16}));
}

TEST(FragmentChoice, AmdAndIntelSubgroupSizes) {
  // AMD-like at subgroup 64: large tiles are 8 subgroups of 64 lanes (512 invocations).
  const CoopmatGemmTiles amd64 = choose_coopmat_gemm_tiles(gpu("AMD-like", 64), kAmd, 4096, 1024, 1024);
  EXPECT_EQ(amd64.size, GemmSizeClass::Large);
  EXPECT_EQ(amd64.invocations(), 512u);
  EXPECT_EQ(amd64.lanes, 64u);
  EXPECT_EQ(choose_coopmat_gemm_tiles(gpu("AMD-like", 32), kAmd, 4096, 1024, 1024).invocations(), 256u);
  // Intel-like 8x16x16: two fragments of 8 rows per subgroup keep ~16 or 32 rows.
  for (uint32_t lanes : {8u, 16u}) {
    const DeviceCaps intel = gpu("Intel-like", lanes);
    const CoopmatGemmTiles s = choose_coopmat_gemm_tiles(intel, kIntel, 16, 512, 512);
    EXPECT_EQ(s.fragment, (FragmentShape{8, 16, 16}));
    EXPECT_EQ(s.wm, 2u);
    EXPECT_EQ(s.bm(), 16u);
    const CoopmatGemmTiles l = choose_coopmat_gemm_tiles(intel, kIntel, 1024, 512, 512);
    EXPECT_EQ(l.wm, 4u);
    EXPECT_EQ(l.bm(), 64u);
    EXPECT_EQ(l.invocations(), 8 * lanes);
  }
}

TEST(FragmentChoice, TilesOverTheDevicesLimitsFallBackToSmallerOnes) {
  DeviceCaps amd = gpu("AMD-like", 64);
  amd.max_workgroup_invocations = 256;  // large needs 512: medium (4 x 64)
  EXPECT_EQ(choose_coopmat_gemm_tiles(amd, kAmd, 4096, 1024, 1024).size, GemmSizeClass::Medium);
  DeviceCaps nvidia = gpu("NVIDIA-like", 32);
  nvidia.max_shared_memory = 16 * 1024;  // large needs 23 KiB, medium 14 KiB
  const CoopmatGemmTiles t = choose_coopmat_gemm_tiles(nvidia, kNvidia, 4096, 1024, 1024);
  EXPECT_EQ(t.size, GemmSizeClass::Medium);
  EXPECT_LE(t.shared_bytes(), nvidia.max_shared_memory);
  nvidia.max_shared_memory = 4 * 1024;  // only one subgroup of one fragment fits
  const CoopmatGemmTiles one = choose_coopmat_gemm_tiles(nvidia, kNvidia, 4096, 1024, 1024);
  EXPECT_EQ(one.invocations(), 32u);
  EXPECT_EQ(one.bm() * one.bn(), 256u);
  nvidia.max_shared_memory = 1024;  // not even that: refused, saying why
  try {
    choose_coopmat_gemm_tiles(nvidia, kNvidia, 4096, 1024, 1024);
    ADD_FAILURE() << "expected a refusal";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("NVIDIA-like's limits"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace longstream::vk
