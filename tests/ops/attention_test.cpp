// Attention: every mask kind, key tables over wrapped rings, all-masked rows, head dims
// 4/16/32/64/128, 1 to several thousand keys; for each kernel, forced by the kernel
// policy: the portable one (attention.comp), the CPU one sharing K/V rows over subgroup
// lanes (attention_lanes.comp, with 64-bit integer loads and with its no-int64 variant as
// on devices without shaderInt64; head dim 4 falls back to the portable one) and the GPU
// one with K/V tiles in shared memory (attention_tiled.comp), with and without subgroup
// shuffles; the fused cooperative-matrix kernel on its fragment emulation
// (attention_flash.comp, flash-emulated: f16 fragments, so its inputs are f16-exact and its
// bound adds the rounding of the softmax weights to f16, see flash_bound); and each
// kernel's f16kv variant (an f16 K/V cache) and i8kv variant (an int8 K/V cache: codes
// and per row and head scales, held to the reference over the dequantised K/V and, within
// int8_bound, over the unquantised ones). The f16 variants and the flash kernel skip
// where f16 storage is unavailable, the int8 ones without 8-bit storage.
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <optional>
#include <string>

#include "graph/ops/attention.hpp"
#include "graph/ops/attention_flash.hpp"
#include "tests/ops/op_harness.hpp"
#include "tests/reference/ops_reference.hpp"

namespace longstream::testing {
namespace {

using graph::Shape;
namespace ops = graph::ops;

struct AttnCase {
  int64_t queries, keys, heads, head_dim, per_frame;
  ops::AttentionMask mask;
  int64_t window;
  int64_t q_frame_offset = 0;  // block-causal / window: frame of the first query
};

// An attention kernel as a kernel policy override (int64=off: lanes' noint64 variant,
// the default where the device lacks shaderInt64).
struct Variant {
  const char* name;  // in test names
  const char* kernels;
};
const Variant kVariants[] = {{"simple", "attention=simple"},
                             {"lanes", "attention=lanes"},
                             {"lanes_noint64", "attention=lanes,int64=off"},
                             {"tiled", "attention=tiled"},
                             {"tiled_nosubgroups", "attention=tiled-nosubgroups"}};
// The fused cooperative-matrix kernel: emulated (lavapipe runs it), and real, which runs
// where the device's cooperative matrices passed their self-test (a GPU's device check)
// and skips elsewhere, saying why.
const Variant kFlashVariants[] = {{"flash_emulated", "attention=flash-emulated"}, {"flash", "attention=flash"}};
std::vector<Variant> all_variants() {
  std::vector<Variant> v(std::begin(kVariants), std::end(kVariants));
  v.insert(v.end(), std::begin(kFlashVariants), std::end(kFlashVariants));
  return v;
}

bool is_flash(const Variant& v) { return std::string(v.kernels).find("flash") != std::string::npos; }

// Forces one attention kernel for the duration of a test. The flash kernel's fragments are
// f16: where f16 storage is unavailable it skips (callers return when IsSkipped()).
class AttentionVariantTest : public DeviceTest {
 protected:
  void use_variant(const Variant& variant) {
    flash_ = is_flash(variant);
    if (flash_) LONGSTREAM_SKIP_WITHOUT_F16(ctx());
    if (flash_) {
      try {
        kernels_.emplace(ctx().device(), variant.kernels);
      } catch (const vk::KernelPolicyError& e) {
        GTEST_SKIP() << e.what();
      }
      return;
    }
    kernels_.emplace(ctx().device(), variant.kernels);
  }
  void TearDown() override {
    kernels_.reset();
    DeviceTest::TearDown();
  }
  // The inputs as the kernel sees them: the flash kernel rounds Q, K and V to f16, so its
  // tests give it f16-exact values and the reference computes with the same ones.
  std::vector<float> kernel_input(std::vector<float> v) const { return flash_ ? round_to_half(std::move(v)) : v; }
  // Compares with the reference `ref`: the f32 kernels within a·max|ref| + r·|ref|; the
  // flash kernel within that plus flash_bound (`ref_abs` is the reference over |V|).
  void expect_near(const std::vector<float>& out, const std::vector<float>& ref, const std::vector<float>& ref_abs,
                   const std::vector<float>& v, size_t keys, double a, double r, const char* label) const;
  std::optional<vk::ScopedKernelPolicy> kernels_;
  bool flash_ = false;
};

std::vector<float> absolute(std::vector<float> v) {
  for (auto& x : v) x = std::fabs(x);
  return v;
}

// The flash kernel's extra error: each softmax weight p_j in (0, 1] is rounded to f16 once
// and the row sum takes the rounded weights, so the output is an exact convex combination
// of the values with weights perturbed by |p~_j - p_j| <= u p_j + eta (u = 2^-10, the unit
// roundoff of either rounding mode a device may use for the conversion; eta = 2^-24, the
// f16 subnormal spacing, for weights below 2^-14). With the row sum >= 1 (its largest
// weight is exp(0)) that gives, per output element,
//   |O~ - O| <= 2 u sum_j w_j |v_j| + 2 eta N max|v|   (N keys),
// where sum_j w_j |v_j| is the attention over |V| (ref_abs).
double flash_bound(double ref_abs, size_t keys, double max_abs_v) {
  const double u = std::ldexp(1.0, -10), eta = std::ldexp(1.0, -24);
  return 2 * u * ref_abs + 2 * eta * double(keys) * max_abs_v;
}

// The int8 cache's error on an attention output: keys and values are off by at most e_k
// and e_v per element (half their rows' scales: reference::quantize_int8; the flash kernel
// also rounds the dequantised values to f16, up to 2^-10 of the largest), so each score
// moves by at most delta = scale * max ||q||_1 * e_k. A softmax over scores moved by at
// most delta has every weight within a factor exp(+-2 delta), so the weights move by at
// most exp(2 delta) - 1 in sum and the output by at most e_v + (exp(2 delta) - 1) max|v|.
double int8_bound(double attn_scale, double max_q_l1, double e_k, double e_v, double max_abs_v) {
  return e_v + std::expm1(2 * attn_scale * max_q_l1 * e_k) * max_abs_v;
}

void AttentionVariantTest::expect_near(const std::vector<float>& out, const std::vector<float>& ref,
                                       const std::vector<float>& ref_abs, const std::vector<float>& v, size_t keys,
                                       double a, double r, const char* label) const {
  if (!flash_) {
    EXPECT_TENSOR_NEAR(out, ref, a, r, label);
    return;
  }
  ASSERT_EQ(out.size(), ref.size());
  double max_ref = 0, max_v = 0;
  for (float x : ref) max_ref = std::max(max_ref, double(std::fabs(x)));
  for (float x : v) max_v = std::max(max_v, double(std::fabs(x)));
  size_t worst = 0, failures = 0;
  double worst_ratio = 0;
  for (size_t i = 0; i < out.size(); ++i) {
    const double bound = a * max_ref + r * std::fabs(ref[i]) + flash_bound(ref_abs[i], keys, max_v);
    const double ratio = std::fabs(double(out[i]) - ref[i]) / bound;
    if (!(ratio <= 1)) ++failures;  // NaN fails too
    if (!(ratio <= worst_ratio)) worst_ratio = ratio, worst = i;
  }
  EXPECT_EQ(failures, 0u) << label << ": worst element " << worst << ": " << out[worst] << " vs " << ref[worst]
                          << " (" << worst_ratio << " of its bound)";
}

const AttnCase kCases[] = {
    {1, 1, 1, 4, 1, ops::AttentionMask::None, 0},
    {5, 3, 2, 16, 1, ops::AttentionMask::None, 0},
    {26, 26, 4, 16, 26, ops::AttentionMask::None, 0},
    {52, 52, 4, 16, 26, ops::AttentionMask::BlockCausal, 0},
    {78, 78, 2, 32, 13, ops::AttentionMask::BlockCausal, 0},
    {91, 91, 2, 16, 13, ops::AttentionMask::Window, 3},
    {25, 25, 4, 32, 1, ops::AttentionMask::FrameTable, 0},
    {9, 9, 16, 128, 1, ops::AttentionMask::FrameTable, 0},
    {413, 2065, 4, 64, 413, ops::AttentionMask::None, 0},
    {33, 4100, 2, 64, 33, ops::AttentionMask::None, 0},
    {40, 120, 3, 32, 20, ops::AttentionMask::BlockCausal, 0, 4},  // queries are frames 4, 5 of 0..5
    {60, 200, 2, 64, 20, ops::AttentionMask::Window, 2, 7},       // frames 7..9 over 0..9, window 2
};

reference::AttentionMask reference_mask(const AttnCase& c, const std::vector<uint32_t>& table) {
  reference::AttentionMask m;
  m.tokens_per_frame = size_t(c.per_frame);
  m.window = size_t(c.window);
  m.query_frame_offset = size_t(c.q_frame_offset);
  switch (c.mask) {
    case ops::AttentionMask::None: m.kind = reference::MaskKind::none; break;
    case ops::AttentionMask::BlockCausal: m.kind = reference::MaskKind::block_causal; break;
    case ops::AttentionMask::Window: m.kind = reference::MaskKind::sliding_window; break;
    case ops::AttentionMask::FrameTable:
      m.kind = reference::MaskKind::frame_table;
      m.table_key_frames = size_t(c.keys / c.per_frame);
      m.visible.assign(table.begin(), table.end());
      break;
  }
  return m;
}

class AttentionTest : public AttentionVariantTest,
                      public ::testing::WithParamInterface<std::tuple<AttnCase, Variant>> {
 protected:
  // Runs case `c` with K and V stored as `kv_dtype` and compares with the reference. With
  // f16, K and V are f16-exact, so the kernel's fp32 arithmetic is held to the f32 bound.
  void check(const AttnCase& c, graph::DType kv_dtype);
};

TEST_P(AttentionTest, MatchesReference) {
  auto [c, variant] = GetParam();
  use_variant(variant);
  if (IsSkipped()) return;
  check(c, graph::DType::F32);
}

void AttentionTest::check(const AttnCase& c, graph::DType kv_dtype) {
  const int64_t W = c.heads * c.head_dim;
  auto q = kernel_input(random_values(size_t(c.queries * W), 1)), k = kernel_input(random_values(size_t(c.keys * W), 2)),
       v = kernel_input(random_values(size_t(c.keys * W), 3));
  const bool int8 = kv_dtype == graph::DType::I8;
  reference::Int8Rows k8, v8;
  if (int8) {
    k8 = reference::quantize_int8(k, size_t(c.keys), size_t(W), size_t(c.head_dim));
    v8 = reference::quantize_int8(v, size_t(c.keys), size_t(W), size_t(c.head_dim));
  }
  if (kv_dtype == graph::DType::F16) {
    k = round_to_half(k);
    v = round_to_half(v);
  }
  // Frame table: a pose-head-like pattern, with row 0 fully masked to test the zero rule.
  const int64_t qf = c.queries / c.per_frame, kf = c.keys / c.per_frame;
  std::vector<uint32_t> table(size_t(qf * kf), 0);
  for (int64_t i = 0; i < qf; ++i)
    for (int64_t j = 0; j < kf; ++j) table[size_t(i * kf + j)] = (i > 0 && j <= i && (j % 3 != 1 || j == i)) ? 1 : 0;
  OpRun run(ctx());
  ops::AttentionArgs a;
  a.q = run.input(Shape{c.queries, W}, q);
  if (kv_dtype == graph::DType::F16) {
    a.k = run.constant(Shape{c.keys, W}, k, kv_dtype);
    a.v = run.constant(Shape{c.keys, W}, v, kv_dtype);
  } else if (int8) {
    a.k = run.int8_codes(Shape{c.keys, W}, k8.codes);
    a.v = run.int8_codes(Shape{c.keys, W}, v8.codes);
    a.k_scale = run.input(Shape{c.keys, c.heads}, k8.scales);
    a.v_scale = run.input(Shape{c.keys, c.heads}, v8.scales);
    a.scale_ld = c.heads;
  } else {
    a.k = run.input(Shape{c.keys, W}, k);
    a.v = run.input(Shape{c.keys, W}, v);
  }
  a.queries = c.queries;
  a.heads = c.heads;
  a.head_dim = c.head_dim;
  a.kv_rows = c.keys;
  a.mask = c.mask;
  a.q_per_frame = a.k_per_frame = c.per_frame;
  a.window = c.window;
  a.q_frame_offset = c.q_frame_offset;
  if (c.mask == ops::AttentionMask::FrameTable) {
    a.visible = run.graph().constant_u32("visible", table);
    a.visible_cols = kf;
  }
  auto out = run.run({ops::attention(run.graph(), a)});
  auto reference_over = [&](const std::vector<float>& keys, const std::vector<float>& values) {
    return reference::attention(q, keys, values, size_t(c.queries), size_t(c.keys), size_t(c.heads), size_t(c.head_dim),
                                1.0 / std::sqrt(double(c.head_dim)), reference_mask(c, table));
  };
  if (int8) {
    if (!flash_) {  // the kernel's own arithmetic: the f32 bound over the values it was given
      const auto kd = reference::dequantize_int8(k8, size_t(c.keys), size_t(W), size_t(c.head_dim));
      const auto vd = reference::dequantize_int8(v8, size_t(c.keys), size_t(W), size_t(c.head_dim));
      EXPECT_TENSOR_NEAR(out[0], reference_over(kd, vd), 2e-6 * std::sqrt(double(c.head_dim)), 2e-6,
                         "attention over the dequantised int8 K/V");
    }
    // The quantisation: against the unquantised K/V, within int8_bound.
    const auto ref = reference_over(k, v), ref_abs = reference_over(k, absolute(v));
    auto largest = [](const std::vector<float>& x) {
      double m = 0;
      for (float e : x) m = std::max(m, double(std::fabs(e)));
      return m;
    };
    double max_q_l1 = 0;
    for (int64_t i = 0; i < c.queries * c.heads; ++i) {
      double l1 = 0;
      for (int64_t d = 0; d < c.head_dim; ++d) l1 += std::fabs(q[size_t(i * c.head_dim + d)]);
      max_q_l1 = std::max(max_q_l1, l1);
    }
    const double rounding = flash_ ? std::ldexp(1.0, -10) : 0.0;  // the flash kernel's f16 staging
    const double e_k = largest(k8.scales) / 2 + rounding * largest(k), e_v = largest(v8.scales) / 2 + rounding * largest(v);
    const double quantisation = int8_bound(1.0 / std::sqrt(double(c.head_dim)), max_q_l1, e_k, e_v, largest(v));
    const double max_ref = largest(ref), max_v = largest(v);
    size_t failures = 0, worst = 0;
    double worst_ratio = 0;
    for (size_t i = 0; i < out[0].size(); ++i) {
      const double bound = 2e-6 * std::sqrt(double(c.head_dim)) * max_ref + quantisation +
                           (flash_ ? flash_bound(ref_abs[i], size_t(c.keys), max_v) : 0.0);
      const double ratio = std::fabs(double(out[0][i]) - ref[i]) / bound;
      if (!(ratio <= 1)) ++failures;
      if (!(ratio <= worst_ratio)) worst_ratio = ratio, worst = i;
    }
    EXPECT_EQ(failures, 0u) << "int8 K/V: worst element " << worst << ": " << out[0][worst] << " vs " << ref[worst] << " ("
                            << worst_ratio << " of the bound " << quantisation << ")";
    return;
  }
  auto ref = reference_over(k, v);
  // fp32 scores and online softmax: error ~ ulps of the largest contributions.
  expect_near(out[0], ref, flash_ ? reference_over(k, absolute(v)) : ref, v, size_t(c.keys),
              2e-6 * std::sqrt(double(c.head_dim)), 2e-6, "attention");
  if (c.mask == ops::AttentionMask::FrameTable) {
    for (int64_t i = 0; i < c.per_frame * W; ++i) EXPECT_EQ(out[0][size_t(i)], 0.0f) << "all-masked row must be 0";
  }
}

// "407q_37k_16h_64d_mask2_from1_lanes": a (case, variant) parameter's test name.
const auto case_and_variant_name = [](const auto& info) {
  const auto& c = std::get<0>(info.param);
  return std::to_string(c.queries) + "q_" + std::to_string(c.keys) + "k_" + std::to_string(c.heads) + "h_" +
         std::to_string(c.head_dim) + "d_mask" + std::to_string(int(c.mask)) +
         (c.q_frame_offset ? "_from" + std::to_string(c.q_frame_offset) : "") + "_" + std::get<1>(info.param).name;
};

INSTANTIATE_TEST_SUITE_P(Shapes, AttentionTest, ::testing::Combine(::testing::ValuesIn(kCases), ::testing::ValuesIn(all_variants())),
                         case_and_variant_name);

// f16 K/V on a subset of the cases: every mask kind, head dims 16 (the lanes kernel falls
// back to the portable one), 32, 64 and 128, thousands of keys.
const AttnCase kF16KvCases[] = {kCases[1], kCases[4], kCases[5], kCases[7], kCases[8], kCases[11]};

class AttentionF16KvTest : public AttentionTest {};

TEST_P(AttentionF16KvTest, MatchesReference) {
  LONGSTREAM_SKIP_WITHOUT_F16(ctx());
  auto [c, variant] = GetParam();
  use_variant(variant);
  check(c, graph::DType::F16);
}

// (The flash kernel's f16 K/V runs with its own cases, AttentionFlashTest.)
INSTANTIATE_TEST_SUITE_P(Shapes, AttentionF16KvTest,
                         ::testing::Combine(::testing::ValuesIn(kF16KvCases), ::testing::ValuesIn(kVariants)),
                         [](const auto& info) {
                           const auto& c = std::get<0>(info.param);
                           return std::to_string(c.queries) + "q_" + std::to_string(c.keys) + "k_" +
                                  std::to_string(c.head_dim) + "d_mask" + std::to_string(int(c.mask)) + "_" +
                                  std::get<1>(info.param).name;
                         });

// Int8 K/V on the f16 cases and in every family: the lanes kernel reads eight codes per
// 64-bit load (head dims 64 and 128 here; the others fall back to the portable kernel).
class AttentionInt8KvTest : public AttentionTest {};

TEST_P(AttentionInt8KvTest, MatchesReference) {
  LONGSTREAM_SKIP_WITHOUT_INT8(ctx());
  auto [c, variant] = GetParam();
  use_variant(variant);
  if (IsSkipped()) return;
  check(c, graph::DType::I8);
}

INSTANTIATE_TEST_SUITE_P(Shapes, AttentionInt8KvTest,
                         ::testing::Combine(::testing::ValuesIn(kF16KvCases), ::testing::ValuesIn(kVariants)),
                         case_and_variant_name);

// The flash kernel on shapes of its own (the emulated fragments; the other kernels have
// these paths covered above): 37-token frames over 1, 10 and 48 cached frames (partial
// 32-key tiles, masks cutting tiles), head dims 20 (padded to 32), 32, 64 and 128 with
// odd query counts (partial 16-query fragments and 64-query blocks).
const AttnCase kFlashCases[] = {
    {37, 37, 2, 64, 37, ops::AttentionMask::None, 0},
    {37, 370, 2, 64, 37, ops::AttentionMask::BlockCausal, 0, 9},
    {37, 1776, 1, 64, 37, ops::AttentionMask::Window, 5, 47},
    {20, 60, 3, 20, 20, ops::AttentionMask::None, 0},
    {17, 51, 2, 128, 17, ops::AttentionMask::BlockCausal, 0, 1},
    {65, 130, 2, 32, 13, ops::AttentionMask::FrameTable, 0},
    {100, 33, 4, 16, 1, ops::AttentionMask::BlockCausal, 0},
};

class AttentionFlashTest : public AttentionTest {};

TEST_P(AttentionFlashTest, MatchesReference) {
  auto [c, variant] = GetParam();
  use_variant(variant);
  if (IsSkipped()) return;
  check(c, graph::DType::F32);
  check(c, graph::DType::F16);
  if (ctx().device().caps().storage_buffer_8bit) check(c, graph::DType::I8);
}

INSTANTIATE_TEST_SUITE_P(Shapes, AttentionFlashTest,
                         ::testing::Combine(::testing::ValuesIn(kFlashCases),
                                            ::testing::ValuesIn(kFlashVariants)),
                         case_and_variant_name);

// A KV ring: anchor frame at rows [0, P), a wrapped ring of recent frames read in two
// pieces, with per-run (params) ranges that change between runs of one recording.
class AttentionRingTest : public AttentionVariantTest, public ::testing::WithParamInterface<Variant> {};

TEST_P(AttentionRingTest, WrappedKvRingWithPerRunRanges) {
  use_variant(GetParam());
  if (IsSkipped()) return;
  const int64_t P = 7, slots = 6, heads = 2, D = 16, Wd = heads * D, rows = P * slots;
  auto q = kernel_input(random_values(size_t(P * Wd), 4)), k = kernel_input(random_values(size_t(rows * Wd), 5)),
       v = kernel_input(random_values(size_t(rows * Wd), 6));
  graph::Graph g(ctx().device());
  auto tq = g.input("q", Shape{P, Wd}), tk = g.input("k", Shape{rows, Wd}), tv = g.input("v", Shape{rows, Wd});
  auto table = g.params("ring", (1 + 2 * ops::kMaxKeyRanges) * 4);
  ops::AttentionArgs a;
  a.q = tq;
  a.k = tk;
  a.v = tv;
  a.queries = P;
  a.heads = heads;
  a.head_dim = D;
  a.kv_rows = rows;
  a.key_table = table;
  g.output(ops::attention(g, a), "out");
  graph::CompiledGraph compiled(ctx(), std::move(g));
  compiled.set_input(tq, q);
  compiled.set_input(tk, k);
  compiled.set_input(tv, v);
  const std::vector<std::vector<std::pair<uint32_t, uint32_t>>> layouts = {
      {{0, uint32_t(P)}},                                                      // anchor only
      {{0, uint32_t(P)}, {uint32_t(4 * P), uint32_t(2 * P)}, {uint32_t(P), uint32_t(2 * P)}},  // wrapped ring
      {{0, uint32_t(P - 1)}, {uint32_t(2 * P + 3), uint32_t(3 * P - 3)}},    // token-granular trim
  };
  for (const auto& ranges : layouts) {
    auto t = ops::key_table(ranges);
    compiled.set_params(table, t.data(), t.size() * 4);
    compiled.run();
    std::vector<reference::KeyRange> ref_ranges;
    size_t keys = 0;
    for (auto [o, l] : ranges) ref_ranges.push_back({o, l}), keys += l;
    auto ref = reference::attention(q, k, v, P, rows, heads, D, 0.25, {}, ref_ranges);
    auto ref_abs = flash_ ? reference::attention(q, k, absolute(v), P, rows, heads, D, 0.25, {}, ref_ranges) : ref;
    expect_near(compiled.read("out"), ref, ref_abs, v, keys, 1e-5, 2e-6, "ring attention");
  }
}

INSTANTIATE_TEST_SUITE_P(Variants, AttentionRingTest, ::testing::ValuesIn(all_variants()),
                         [](const auto& info) { return std::string(info.param.name); });

}  // namespace
}  // namespace longstream::testing

namespace longstream::testing {
namespace {

// The flash kernel's tiles from the device limits (no device needed): the head dimension
// padded to the fragment sides, 32-key tiles, as many query fragments (up to 4) as fit
// 48 KiB of shared memory or the device's limit, and a clear refusal where none fits.
TEST(FlashTiling, FitsTheSharedMemory) {
  vk::DeviceCaps caps;
  caps.name = "test device";
  caps.subgroup_size = 32;
  caps.max_shared_memory = 64 * 1024;
  caps.max_workgroup_invocations = 1024;
  auto t = ops::flash_tiling(caps, vk::emulated_fragment_shape(), 64);
  EXPECT_EQ(t.padded_dim, 64u);
  EXPECT_EQ(t.tile_keys, 32u);
  EXPECT_EQ(t.subgroups, 4u);
  // 2·64·64 (Q) + 4·32·64 (K, V) + 6·64·32 (S, P) + 12·64 + 8·32 bytes.
  EXPECT_EQ(t.shared_bytes, 8192u + 8192u + 12288u + 768u + 256u);
  EXPECT_EQ(ops::flash_tiling(caps, vk::emulated_fragment_shape(), 20).padded_dim, 32u);
  EXPECT_EQ(ops::flash_tiling(caps, vk::emulated_fragment_shape(), 4).padded_dim, 16u);
  // Head dim 128: 46,080 bytes at 4 fragments fits 48 KiB; a 32 KiB device takes 2.
  EXPECT_EQ(ops::flash_tiling(caps, vk::emulated_fragment_shape(), 128).subgroups, 4u);
  caps.max_shared_memory = 32 * 1024;
  EXPECT_EQ(ops::flash_tiling(caps, vk::emulated_fragment_shape(), 128).subgroups, 2u);
  EXPECT_LE(ops::flash_tiling(caps, vk::emulated_fragment_shape(), 128).shared_bytes, 32u * 1024);
  // Workgroup-size limit: 64 invocations allow 2 subgroups of 32.
  caps.max_shared_memory = 64 * 1024;
  caps.max_workgroup_invocations = 64;
  EXPECT_EQ(ops::flash_tiling(caps, vk::emulated_fragment_shape(), 64).subgroups, 2u);
  caps.max_shared_memory = 8 * 1024;
  try {
    ops::flash_tiling(caps, vk::emulated_fragment_shape(), 256);
    ADD_FAILURE() << "expected a refusal";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("head_dim 256 needs"), std::string::npos) << e.what();
  }
}

// The real fragments take the policy's shape (the device's NV f16 shape: KernelPolicy tests).
TEST(FlashTiling, RealFragmentsUseThePolicysShape) {
  vk::DeviceCaps caps;
  caps.name = "test device";
  caps.subgroup_size = 32;
  caps.max_shared_memory = 48 * 1024;
  caps.max_workgroup_invocations = 1024;
  vk::KernelPolicy policy;
  EXPECT_THROW(policy.fragments(false), std::logic_error);  // coopmat off: no real fragments
  policy.real_fragments = {vk::FragmentShape{16, 8, 16}};
  auto t = ops::flash_tiling(caps, policy.fragments(false).front(), 20);
  EXPECT_EQ(t.m, 16u);
  EXPECT_EQ(t.n, 8u);
  EXPECT_EQ(t.padded_dim, 32u);  // a multiple of n = 8 and k = 16
  EXPECT_EQ(ops::flash_tiling(caps, policy.fragments(true).front(), 20).n, 16u);
}

}  // namespace
}  // namespace longstream::testing
