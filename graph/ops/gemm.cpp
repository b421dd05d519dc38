#include "graph/ops/gemm.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>
#include <vector>

#include "graph/int8_matrix.hpp"
#include "graph/workgroups.hpp"
#include "runtime/device.hpp"
#include "runtime/fragment_choice.hpp"

namespace longstream::graph::ops {

namespace {

// Columns per lane: the most (up to 4) whose padding of N to whole tiles stays within
// 10% of the least padding any choice gives (N = 7 takes 1, N = 24 with 8 lanes 3).
uint32_t columns_per_lane(uint64_t N, uint32_t lanes) {
  auto padded = [&](uint32_t tn) { return (N + lanes * tn - 1) / (lanes * tn) * (lanes * tn); };
  uint64_t least = padded(1);
  for (uint32_t tn = 2; tn <= 4; ++tn) least = std::min(least, padded(tn));
  for (uint32_t tn = 4; tn > 1; --tn)
    if (padded(tn) * 10 <= least * 11) return tn;
  return 1;
}

// The x elements a GEMM reads: dense rows up to the last one's K, or the whole conv input.
Tensor x_extent(const GemmArgs& a, int64_t x_ld) {
  Tensor x = a.x;
  if (!a.conv) x.shape = Shape{(a.M - 1) * x_ld + a.K};
  return x;
}

// Whether linear_regblock's texel variant can read this GEMM: quads of k (K, the x row
// stride or Cin multiples of 4), both views at the device's offset alignment (storages
// start 256-aligned) and within its texel count, and a fused LayerNorm's affine in pairs.
bool texel_loads_fit(const vk::DeviceCaps& caps, const GemmArgs& a, int64_t run, bool f16, bool i8) {
  if (a.ln_stats.valid() && (a.ln_gamma.offset % 8 || a.ln_beta.offset % 8)) return false;
  const uint64_t align = std::max<uint64_t>(caps.min_texel_buffer_offset_alignment, 1);
  const uint64_t w_texels = a.w.bytes() / (i8 ? 4 : f16 ? 8 : 16), x_texels = x_extent(a, a.x_ld ? a.x_ld : a.K).bytes() / 16;
  return a.K % 4 == 0 && run % 4 == 0 && align <= 256 && a.x.offset % align == 0 && a.w.offset % align == 0 &&
         w_texels <= caps.max_texel_buffer_elements && x_texels <= caps.max_texel_buffer_elements;
}

}  // namespace

void gemm(Graph& g, const GemmArgs& a) {
  if (a.x.dtype != DType::F32 || a.y.dtype != DType::F32) throw std::invalid_argument(a.label + ": activations are f32");
  const bool residual = a.epilogue == Epilogue::ResidualScale || a.epilogue == Epilogue::Residual ||
                        a.epilogue == Epilogue::ReluResidual;
  if (residual && !a.residual.valid()) throw std::invalid_argument(a.label + ": epilogue needs a residual");
  if (a.epilogue == Epilogue::ResidualScale && !a.gamma.valid()) throw std::invalid_argument(a.label + ": needs gamma");
  const uint64_t M = static_cast<uint64_t>(a.M), N = static_cast<uint64_t>(a.N);
  const int64_t x_ld = a.x_ld ? a.x_ld : a.K;
  const int64_t y_ld = a.y_ld ? a.y_ld : a.N;
  const uint32_t epilogue = static_cast<uint32_t>(a.epilogue);
  const bool f16 = a.w.dtype == DType::F16, i8 = a.w.dtype == DType::I8;
  // int8 W: the codes and their row scales (graph/int8_matrix.hpp); the kernels apply the
  // scales to the k sums (linear_common.glsl).
  if (i8 && (a.w.offset != 0 || a.w.shape[0] != a.N))
    throw std::invalid_argument(a.label + ": int8 weights must be a whole [N, ...] tensor (codes, then row scales)");
  const Tensor w_scale = i8 ? int8_row_scales(a.w) : Tensor{};
  const bool ln = a.ln_stats.valid();
  if (ln && (a.conv || a.relu_x || !a.ln_gamma.valid() || !a.ln_beta.valid() || a.ln_gamma.numel() != a.K ||
             a.ln_beta.numel() != a.K || a.ln_stats.numel() < 2 * a.M))
    throw std::invalid_argument(a.label + ": a fused LayerNorm needs dense x, [M, 2] statistics and a [K] affine");

  Node node;
  node.label = ln ? a.label + "+ln" : a.label;
  const uint32_t x_mode = a.conv ? 1 : ln ? 2 : 0, relu = a.relu_x ? 1 : 0, out_mode = a.shuffle ? 1 : 0;
  const vk::GemmKernel kernel = g.policy().gemm;
  if (kernel == vk::GemmKernel::CooperativeMatrix || kernel == vk::GemmKernel::CooperativeMatrixEmulated) {
    // Tensor cores (or their emulation): per GEMM the fragment shape that pads M, N, K least
    // and tiles by the size class of M within the device's limits (runtime/fragment_choice.hpp).
    // f32 weights are rounded to f16 as they are staged (linear_coopmat.comp). Untuned: no
    // GPU has run it yet.
    const bool emulated = kernel == vk::GemmKernel::CooperativeMatrixEmulated;
    const bool khr = !emulated && g.policy().fragment_api() == vk::FragmentApi::Khr;
    const auto& caps = g.device().caps();
    const std::vector<vk::FragmentShape> shapes = g.policy().fragments(emulated);
    const vk::CoopmatGemmTiles t = vk::choose_coopmat_gemm_tiles(caps, shapes, M, N, static_cast<uint64_t>(a.K));
    const vk::FragmentShape f = t.fragment;
    const uint32_t bm = t.bm(), bn = t.bn(), wg = t.invocations();
    node.pipeline = vk::pipeline_key<shaders::linear_coopmat>(
        {.f16w = f16, .i8w = i8, .emu = emulated, .khr = khr},
        {.workgroup_size = wg, .WM = t.wm, .WN = t.wn, .EPILOGUE = epilogue, .SGM = t.sgm, .SGN = t.sgn, .BK = t.bk,
         .X_MODE = x_mode, .X_RELU = relu, .OUT_MODE = out_mode, .CM_M = f.m, .CM_N = f.n, .CM_K = f.k, .CM_SG = t.lanes},
        caps.subgroup_size_control ? t.lanes : 0, true);
    split_groups(((M + bm - 1) / bm) * ((N + bn - 1) / bn) * wg, wg, node.groups);
    node.choice = std::string(emulated ? "emulated" : khr ? "khr" : "nv") + " " + t.describe();
  } else if (kernel != vk::GemmKernel::SharedTiled) {
    // Tile shape measured on lavapipe (docs/performance.md): a subgroup owns 24 rows x
    // (lanes * tn) columns, its x loads in 2 row groups (16 rows in 4 with texel loads,
    // whose 4 k per lane need fewer lanes along k); fewer rows when M is small. The policy
    // admits the subgroup kernels only where shuffles work at a fixed power-of-two size.
    const bool subgroups = kernel != vk::GemmKernel::RegisterBlockedNoSubgroups;
    const uint32_t lanes = subgroups ? g.device().caps().subgroup_size : 1;
    const uint32_t wg = 64;
    const int64_t run = a.conv ? a.cin : x_ld;  // consecutive k in x: a row, or a pixel's channels
    const bool texel = kernel == vk::GemmKernel::RegisterBlockedTexel && texel_loads_fit(g.device().caps(), a, run, f16, i8);
    uint32_t bm = lanes == 1 ? 8 : texel ? 16 : 24, xr = lanes == 1 ? 1 : texel && lanes % 4 == 0 ? 4 : 2;
    if (M < bm) {
      bm = static_cast<uint32_t>(M);
      if (bm % xr) xr = 1;
    }
    const uint32_t tn = columns_per_lane(N, lanes);
    // 64-bit loads: pairs of consecutive k of x (rows, or conv pixels' channels) and of W
    // (quads for f16 W, up to eight int8 codes), so K, the x row stride (or Cin) and both
    // base offsets must allow them.
    const bool wide = a.K % (i8 ? 8 : f16 ? 4 : 2) == 0 && run % 2 == 0 && a.x.offset % 8 == 0 && a.w.offset % 8 == 0 &&
                      (!ln || (a.ln_gamma.offset % 8 == 0 && a.ln_beta.offset % 8 == 0));
    if (texel) {
      node.texels = {{a.w, i8    ? VK_FORMAT_R8G8B8A8_SINT
                           : f16 ? VK_FORMAT_R16G16B16A16_SFLOAT
                                 : VK_FORMAT_R32G32B32A32_SFLOAT},
                     {x_extent(a, x_ld), VK_FORMAT_R32G32B32A32_SFLOAT}};
      node.choice = "texel";
    }
    node.pipeline = vk::pipeline_key<shaders::linear_regblock>(
        {.f16w = f16, .i8w = i8, .nosg = lanes == 1, .noint64 = !g.policy().int64, .texel = texel},
        {.workgroup_size = wg, .BM = bm, .TN = tn, .EPILOGUE = epilogue, .WIDE = wide ? 1u : 0u, .SG = lanes,
         .XR = xr, .X_MODE = x_mode, .X_RELU = relu, .OUT_MODE = out_mode},
        lanes > 1 && g.device().caps().subgroup_size_control ? lanes : 0);
    const uint64_t tiles = ((M + bm - 1) / bm) * ((N + lanes * tn - 1) / (lanes * tn));
    split_groups(tiles * lanes, wg, node.groups);
  } else {
    const vk::TiledGemmTiles t;
    node.pipeline = vk::pipeline_key<shaders::linear_tiled>(
        {.f16w = f16, .i8w = i8}, {.workgroup_size = t.invocations(), .TM = t.tm, .TN = t.tn, .EPILOGUE = epilogue, .BM = t.bm,
                        .BN = t.bn, .BK = t.bk, .X_MODE = x_mode, .X_RELU = relu, .OUT_MODE = out_mode});
    split_groups(((M + t.bm - 1) / t.bm) * ((N + t.bn - 1) / t.bn) * t.invocations(), t.invocations(), node.groups);
  }
  const Tensor& none = a.x;  // stands in for absent optional pointers (never read)
  auto u = [](int64_t v) { return static_cast<uint32_t>(v); };
  // Both GEMM families take linear_common.glsl's push block.
  node.set_push(shaders::linear_common_push{.x = node.address(a.x),
                                          .w = node.address(a.w),
                                          .b = node.address(a.b.valid() ? a.b : none),
                                          .y = node.address(a.y),
                                          .res = node.address(a.residual.valid() ? a.residual : none),
                                          .gamma = node.address(a.gamma.valid() ? a.gamma : none),
                                          .stats = node.address(ln ? a.ln_stats : none),
                                          .ln_w = node.address(ln ? a.ln_gamma : none),
                                          .ln_b = node.address(ln ? a.ln_beta : none),
                                          .w_scale = node.address(i8 ? w_scale : none),
                                          .M = u(a.M),
                                          .N = u(a.N),
                                          .K = u(a.K),
                                          .ldx = u(x_ld),
                                          .ldy = u(y_ld),
                                          .has_bias = a.b.valid() ? 1u : 0u,
                                          .in_w = u(a.in_w),
                                          .in_h = u(a.in_h),
                                          .cin = u(a.cin),
                                          .out_w = u(a.out_w),
                                          .kernel = u(a.kh | (a.kw << 16)),
                                          .stride_pad = u(a.stride | (a.pad << 16))});

  // Strided views touch a wider footprint than their shape; barriers must see all of it.
  Tensor x_span = x_extent(a, x_ld), y_span = a.y;
  if (!a.shuffle) y_span.shape = Shape{(a.M - 1) * y_ld + a.N};
  node.reads = {x_span, a.w};
  if (i8) node.reads.push_back(w_scale);
  if (a.b.valid()) node.reads.push_back(a.b);
  if (a.residual.valid()) node.reads.push_back(a.shuffle ? a.residual : [&] { Tensor r = a.residual; r.shape = y_span.shape; return r; }());
  if (a.gamma.valid()) node.reads.push_back(a.gamma);
  if (ln) node.reads.insert(node.reads.end(), {a.ln_stats, a.ln_gamma, a.ln_beta});
  node.writes = {y_span};
  node.flops = 2.0 * double(a.M) * double(a.N) * double(a.K);
  node.bytes_moved = double(a.x.bytes() + a.w.bytes() + (i8 ? w_scale.bytes() : 0) + a.y.bytes());
  g.add(std::move(node));
}

}  // namespace longstream::graph::ops
