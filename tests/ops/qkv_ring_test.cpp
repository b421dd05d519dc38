// QK-norm + RoPE fused with the K/V cache append (qk_norm_rope with a ring, kernel policy
// fuse-qkv) against the C++ references composed (head LayerNorm, 2D RoPE, the ring's row
// placement), and against the separate path (qk_norm_rope, then ring_write) bit for bit:
// anchor rows, the ring and a wrapped ring tail, f32, f16 and int8 caches (codes and per
// row, part and head scales against reference::quantize_int8), odd head counts.
#include <cmath>

#include "graph/ops/ring_write.hpp"
#include "graph/ops/rope.hpp"
#include "tests/ops/op_harness.hpp"
#include "tests/reference/ops_reference.hpp"

namespace longstream::testing {
namespace {

using graph::DType;
using graph::Shape;
namespace ops = graph::ops;

struct RingCase {
  int64_t tokens, heads, head_dim, max_pos;
  bool norm, rope;
};
// Awkward shapes: one token, odd head counts, head dims from 4 to 64, rows past a subgroup.
const RingCase kRingCases[] = {{1, 1, 4, 0, true, true},    {5, 3, 12, 3, true, true},  {7, 1, 8, 2, true, false},
                               {13, 5, 16, 4, false, true}, {26, 4, 64, 5, true, true}};

struct RingRun {
  std::vector<std::vector<float>> qkv;  // after each run
  std::vector<float> ring;              // after the last run
  std::vector<float> scales;            // int8: the ring's scales [rows, 2 * heads]
};

// Runs the op(s) once per slot (anchor, ring, wrapped ring) on one recording.
RingRun run_ring(vk::Context& ctx, const RingCase& c, DType dtype, bool fused, const std::vector<float>& qkv,
                 const std::vector<float> (&affine)[4], const std::vector<uint32_t>& pos,
                 const std::vector<float>& cos_t, const std::vector<float>& sin_t, int64_t ring_ld, int64_t ring_rows,
                 const std::vector<std::pair<uint32_t, uint32_t>>& slots) {
  const int64_t C = c.heads * c.head_dim, T = c.tokens;
  graph::Graph g(ctx.device());
  auto t = g.input("qkv", Shape{T, 3 * C});
  std::vector<std::unique_ptr<graph::DeviceTensor>> keep;
  auto constant = [&](const std::vector<float>& v) {
    keep.push_back(std::make_unique<graph::DeviceTensor>(ctx, Shape{int64_t(v.size())}, DType::F32, "affine"));
    keep.back()->upload(ctx, v);
    return g.external(*keep.back());
  };
  graph::DeviceTensor ring(ctx, Shape{T + ring_rows, ring_ld}, dtype, "ring", graph::Int8Layout::Codes);
  ring.zero(ctx);
  graph::DeviceTensor scales(ctx, Shape{T + ring_rows, 2 * c.heads}, DType::F32, "scales");
  scales.zero(ctx);
  const graph::Tensor ring_scales = dtype == DType::I8 ? g.external(scales) : graph::Tensor{};
  auto slot = g.params("slot", 8);
  ops::QkNormRopeArgs a;
  a.qkv = t;
  a.tokens = T;
  a.heads = c.heads;
  a.head_dim = c.head_dim;
  a.norm = c.norm;
  a.q_gamma = constant(affine[0]);
  a.q_beta = constant(affine[1]);
  a.k_gamma = constant(affine[2]);
  a.k_beta = constant(affine[3]);
  a.rope = c.rope;
  a.positions = g.constant_u32("pos", pos);
  a.position_period = T;
  a.cos_table = g.constant_f32("cos", cos_t);
  a.sin_table = g.constant_f32("sin", sin_t);
  if (fused) {
    a.ring = g.external(ring);
    a.slot = slot;
    a.ring_ld = ring_ld;
    a.anchor_rows = T;
    a.ring_rows = ring_rows;
    a.ring_scales = ring_scales;
  }
  ops::qk_norm_rope(g, a);
  if (!fused) {
    graph::Tensor k = t;
    k.offset += uint64_t(C) * 4;
    ops::ring_write(g, {.src = k, .rows = T, .cols = 2 * C, .src_ld = 3 * C, .ring = g.external(ring), .ring_ld = ring_ld,
                        .anchor_rows = T, .ring_rows = ring_rows, .slot = slot, .scales = ring_scales,
                        .head_dim = c.head_dim});
  }
  g.output(t, "qkv");
  graph::CompiledGraph compiled(ctx, std::move(g));
  RingRun out;
  for (auto [mode, tail] : slots) {
    uint32_t s[2] = {mode, tail};
    compiled.set_params(slot, s, sizeof s);
    compiled.set_input(t, qkv);
    compiled.run();
    out.qkv.push_back(compiled.read(t));
  }
  out.ring = ring.download(ctx);
  out.scales = scales.download(ctx);
  return out;
}

// An int8 ring against the reference quantisation of the f32 cache `ring_ref` (its k | v
// columns, in runs of head_dim): each scale to float rounding (the device's division may
// differ by an ulp), each code within one of the reference's (a value on a rounding
// boundary may go either way), and every value within the stated bound, half a scale.
void expect_int8_ring(const RingRun& got, const std::vector<float>& ring_ref, int64_t rows, int64_t ring_ld, int64_t C,
                      int64_t head_dim) {
  std::vector<float> kv(size_t(rows * 2 * C)), codes(kv.size());
  for (int64_t r = 0; r < rows; ++r)
    for (int64_t j = 0; j < 2 * C; ++j) {
      kv[size_t(r * 2 * C + j)] = ring_ref[size_t(r * ring_ld + j)];
      codes[size_t(r * 2 * C + j)] = got.ring[size_t(r * ring_ld + j)];
    }
  const auto ref = reference::quantize_int8(kv, size_t(rows), size_t(2 * C), size_t(head_dim));
  EXPECT_TENSOR_NEAR(got.scales, ref.scales, 0.0, 3e-7, "int8 ring scales");
  const auto dequantised = reference::dequantize_int8({codes, got.scales}, size_t(rows), size_t(2 * C), size_t(head_dim));
  for (size_t i = 0; i < kv.size(); ++i) {
    ASSERT_LE(std::fabs(codes[i] - ref.codes[i]), 1.0f) << "code " << i;
    const float scale = got.scales[i / size_t(head_dim)];
    ASSERT_LE(std::fabs(dequantised[i] - kv[i]), 0.5f * scale * (1 + 1e-6f)) << "value " << i;
  }
}

class QkvRingTest : public DeviceTest, public ::testing::WithParamInterface<std::tuple<RingCase, DType>> {};

TEST_P(QkvRingTest, FusedAppendMatchesTheReferenceAndTheSeparatePasses) {
  const auto [c, dtype] = GetParam();
  if (dtype == DType::F16) LONGSTREAM_SKIP_WITHOUT_F16(ctx());
  if (dtype == DType::I8) LONGSTREAM_SKIP_WITHOUT_INT8(ctx());
  const int64_t C = c.heads * c.head_dim, T = c.tokens, quarter = c.head_dim / 4;
  const int64_t ring_ld = 2 * C + 3, ring_rows = T + 2;  // a padded cache row; the last slot wraps
  auto qkv = random_values(size_t(T * 3 * C), 21, 1.5f);
  const std::vector<float> affine[4] = {random_values(size_t(c.head_dim), 22), random_values(size_t(c.head_dim), 23),
                                        random_values(size_t(c.head_dim), 24), random_values(size_t(c.head_dim), 25)};
  std::vector<int32_t> pos(size_t(2 * T));
  for (int64_t i = 0; i < T; ++i) {
    pos[size_t(2 * i)] = int32_t(i % (c.max_pos + 1));
    pos[size_t(2 * i + 1)] = int32_t((i * 5) % (c.max_pos + 1));
  }
  std::vector<float> cos_t(size_t((c.max_pos + 1) * quarter)), sin_t(cos_t.size());
  for (int64_t p = 0; p <= c.max_pos; ++p)
    for (int64_t j = 0; j < quarter; ++j) {
      float angle = float(p) * reference::rope_inv_freq(size_t(j), size_t(c.head_dim / 2), 100.0f);
      cos_t[size_t(p * quarter + j)] = float(std::cos(double(angle)));
      sin_t[size_t(p * quarter + j)] = float(std::sin(double(angle)));
    }
  const std::vector<uint32_t> pos_u(pos.begin(), pos.end());
  const std::vector<std::pair<uint32_t, uint32_t>> slots = {{0, 0}, {1, 0}, {1, uint32_t(T + 1)}};

  // Reference: q and k per head normalised and rotated; the ring holds k | v at each slot's rows.
  std::vector<int32_t> py, px;
  for (int64_t i = 0; i < T; ++i) {
    py.push_back(pos[size_t(2 * i)]);
    px.push_back(pos[size_t(2 * i + 1)]);
  }
  std::vector<float> part_ref[3];
  for (int part = 0; part < 3; ++part) {
    std::vector<float> x(size_t(T * C));
    for (int64_t i = 0; i < T; ++i)
      for (int64_t j = 0; j < C; ++j) x[size_t(i * C + j)] = qkv[size_t(i * 3 * C + part * C + j)];
    if (part < 2 && c.norm)
      x = reference::head_layer_norm(x, size_t(T), size_t(c.heads), size_t(c.head_dim), affine[2 * part],
                                     affine[2 * part + 1], 1e-5f);
    if (part < 2 && c.rope) x = reference::rope2d(x, size_t(T), size_t(c.heads), size_t(c.head_dim), py, px, 100.0f);
    part_ref[part] = x;
  }
  std::vector<float> q_ref = qkv, ring_ref(size_t((T + ring_rows) * ring_ld), 0.0f);
  for (int64_t i = 0; i < T; ++i)
    for (int64_t j = 0; j < C; ++j) q_ref[size_t(i * 3 * C + j)] = part_ref[0][size_t(i * C + j)];
  for (auto [mode, tail] : slots)
    for (int64_t i = 0; i < T; ++i) {
      const int64_t row = mode == 0 ? i : T + (int64_t(tail) + i) % ring_rows;
      for (int64_t j = 0; j < 2 * C; ++j)
        ring_ref[size_t(row * ring_ld + j)] = part_ref[1 + j / C][size_t(i * C + j % C)];
    }
  if (dtype == DType::F16) ring_ref = round_to_half(ring_ref);

  const RingRun fused = run_ring(ctx(), c, dtype, true, qkv, affine, pos_u, cos_t, sin_t, ring_ld, ring_rows, slots);
  const RingRun separate = run_ring(ctx(), c, dtype, false, qkv, affine, pos_u, cos_t, sin_t, ring_ld, ring_rows, slots);
  if (dtype == DType::I8) {
    expect_int8_ring(fused, ring_ref, T + ring_rows, ring_ld, C, c.head_dim);
  } else {
    // An f16 cache value may round the other way from the reference's: one f16 step (2^-10 relative).
    const double ring_tol = dtype == DType::F16 ? 1e-3 : 3e-6;
    EXPECT_TENSOR_NEAR(fused.ring, ring_ref, ring_tol, ring_tol, "fused ring");
  }
  EXPECT_EQ(fused.ring, separate.ring) << "the fused and the separate cache writes differ";
  EXPECT_EQ(fused.scales, separate.scales) << "the fused and the separate cache writes differ in their scales";
  for (size_t r = 0; r < slots.size(); ++r) {
    // Fused: q rewritten, k and v as the GEMM wrote them.
    EXPECT_TENSOR_NEAR(fused.qkv[r], q_ref, 3e-6, 3e-6, "fused qkv, run " + std::to_string(r));
    for (int64_t i = 0; i < T; ++i)
      for (int64_t j = 0; j < 3 * C; ++j) {
        const size_t at = size_t(i * 3 * C + j);
        if (j < C) {
          ASSERT_EQ(fused.qkv[r][at], separate.qkv[r][at]) << "q of token " << i << ", channel " << j;
        } else {
          ASSERT_EQ(fused.qkv[r][at], qkv[at]) << "k/v of token " << i << ", channel " << j;
        }
      }
  }
}

using QkvRingArgsTest = DeviceTest;

TEST_F(QkvRingArgsTest, RefusesACacheTooSmall) {
  graph::Graph g(ctx().device());
  auto t = g.input("qkv", Shape{4, 3 * 8});
  graph::DeviceTensor ring(ctx(), Shape{4 + 3, 16}, DType::F32, "ring");
  ops::QkNormRopeArgs a;
  a.qkv = t;
  a.tokens = 4;
  a.heads = 2;
  a.head_dim = 4;
  a.ring = g.external(ring);
  a.slot = g.params("slot", 8);
  a.ring_ld = 16;
  a.anchor_rows = 4;
  a.ring_rows = 3;  // fewer ring rows than tokens
  EXPECT_THROW(ops::qk_norm_rope(g, a), std::invalid_argument);
  a.ring_rows = 4;  // 8 rows, but the tensor has 7
  EXPECT_THROW(ops::qk_norm_rope(g, a), std::invalid_argument);
  a.ring_rows = 3;
  a.anchor_rows = 3;
  a.tokens = 3;
  EXPECT_NO_THROW(ops::qk_norm_rope(g, a));
}

INSTANTIATE_TEST_SUITE_P(Shapes, QkvRingTest, ::testing::Combine(::testing::ValuesIn(kRingCases), ::testing::Values(DType::F32, DType::F16, DType::I8)),
                         [](const auto& info) {
                           const RingCase& c = std::get<0>(info.param);
                           return std::to_string(c.tokens) + "t_" + std::to_string(c.heads) + "h_" +
                                  std::to_string(c.head_dim) + "d" + (c.norm ? "_norm" : "") + (c.rope ? "_rope" : "") +
                                  "_" + graph::dtype_name(std::get<1>(info.param));
                         });

}  // namespace
}  // namespace longstream::testing
