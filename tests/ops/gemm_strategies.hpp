#pragma once
// The GEMM families the op tests run, as kernel policy overrides.
namespace longstream::testing {

// A GEMM family as a kernel policy override; int64=off selects the register-blocked
// kernels' noint64 variants (uvec2 loads; where the device lacks shaderInt64 they are the
// default, so the first and second rows then run the same kernel).
// f16_inputs: the kernel rounds x and W to f16 (cooperative matrices), so the tests give
// it f16-representable values and skip where f16 is unavailable. tensor_cores: the real
// cooperative-matrix fragments, skipped where the device has none (every CI device); the
// device check runs them on a GPU.
struct Strategy {
  const char* name;  // in test names
  const char* kernels;
  bool f16_inputs = false;
  bool tensor_cores = false;
};
inline constexpr Strategy kStrategies[] = {{"regblock", "gemm=regblock"},
                                           {"regblock_texel", "gemm=regblock-texel"},
                                           {"regblock_noint64", "gemm=regblock,int64=off"},
                                           {"regblock_nosubgroups", "gemm=regblock-nosubgroups"},
                                           {"regblock_nosubgroups_noint64", "gemm=regblock-nosubgroups,int64=off"},
                                           {"tiled", "gemm=tiled"},
                                           {"coopmat_emulated", "gemm=coopmat-emulated", true},
                                           {"coopmat", "gemm=coopmat", true, true}};

}  // namespace longstream::testing
