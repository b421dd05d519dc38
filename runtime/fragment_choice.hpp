#pragma once
// Which fragment shape and tiles a cooperative-matrix kernel uses, per problem rather than
// one per device: the shape with the least padding of the problem's M, N, K among those the
// policy allows (ncnn's way), and for the GEMM tiles by the size class of M (small, medium,
// large, as llama.cpp's matmul pipelines), each checked against the device's shared memory
// and invocation limits, falling back to a smaller tile rather than failing. Pure functions
// of the device's limits, so they are tested with fake capabilities.
#include <cstdint>
#include <span>
#include <string>

#include "runtime/device_info.hpp"

namespace longstream::vk {

// The shape of `shapes` (not empty) whose padded problem (M, N, K each rounded up to the
// fragment's side) is smallest; ties go to the larger fragment (fewer multiply-accumulates),
// then to the earlier shape (the driver's order).
FragmentShape choose_fragment_shape(std::span<const FragmentShape> shapes, uint64_t M, uint64_t N, uint64_t K);

enum class GemmSizeClass { Small, Medium, Large };
const char* gemm_size_class_name(GemmSizeClass c);  // "small", "medium", "large"

// linear_coopmat.comp's tiling: a workgroup of sgm x sgn subgroups, each wm x wn
// accumulator fragments, k staged bk at a time.
struct CoopmatGemmTiles {
  FragmentShape fragment;
  GemmSizeClass size = GemmSizeClass::Medium;  // the class whose tiles these are
  uint32_t wm = 1, wn = 1, sgm = 1, sgn = 1, bk = 32;
  uint32_t lanes = 32;  // the subgroup size the pipeline pins
  uint32_t bm() const { return sgm * wm * fragment.m; }
  uint32_t bn() const { return sgn * wn * fragment.n; }
  uint32_t invocations() const { return sgm * sgn * lanes; }
  uint32_t shared_bytes() const;  // as linear_coopmat.comp declares its shared arrays
  // "16x16x16 large 2x4x(2x1) bk32": shape, class, subgroups and fragments per subgroup.
  std::string describe() const;
  bool operator==(const CoopmatGemmTiles&) const = default;
};

// The shared-memory tiled GEMM's fixed tiles (linear_tiled.comp, the GPU default without
// tensor cores; graph/ops/gemm.cpp), which the start-up fragment timing compares with.
struct TiledGemmTiles {
  uint32_t tm = 4, tn = 4, bm = 64, bn = 64, bk = 16;
  uint32_t invocations() const { return (bm / tm) * (bn / tn); }
};

// Size classes: M <= 32 small (one row of subgroups, 16-row blocks), M <= 256 medium
// (2 x 2 subgroups of ~32 x 32 outputs), larger M large (2 x 4 subgroups). Where a class's
// tiles exceed maxComputeSharedMemorySize or maxComputeWorkGroupInvocations the next smaller
// class is taken, down to one subgroup of one fragment; std::invalid_argument if even that
// does not fit.
CoopmatGemmTiles choose_coopmat_gemm_tiles(const DeviceCaps& caps, std::span<const FragmentShape> shapes, uint64_t M,
                                           uint64_t N, uint64_t K);

}  // namespace longstream::vk
