// The four inference procedures of the tiny golden case (full/, batch_refresh/,
// stream_causal/, stream_window/) against the official outputs, at the README
// section 10 tolerance |x - ref| <= 3e-5 max|ref| + 3e-5 |ref|; the streaming ones with
// f16 K/V caches, two with the cooperative-matrix GEMM (emulated fragments, which round
// every GEMM input to f16) and two with the fused flash-attention kernel on its fragment
// emulation (Q, K, V and the softmax weights rounded to f16), whose errors are reported
// (f16 rounding is outside that float32 bound, as for f16 weights); and all four with int8
// weights (K/V f32 and f16), held to the bound docs/numerics.md states for them.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <tuple>
#include <vector>

#include "engine/stream/procedures.hpp"
#include "engine/weights/weight_set.hpp"
#include "tests/support/compare.hpp"
#include "tests/support/device_fixture.hpp"
#include "tests/support/golden.hpp"
#include "tests/support/param_names.hpp"

namespace longstream::testing {
namespace {

// The int8-weight bounds (docs/numerics.md, "Int8 weights"), of max|ref| per output.
constexpr double kInt8MaxRelative = 0.1, kInt8MeanRelative = 0.05;

class ProcedureTest : public DeviceTest, public ::testing::WithParamInterface<const char*> {};

// Per output of a procedure: max |x - ref| / max|ref| and mean |x - ref| / max|ref|.
struct RelativeErrors {
  std::string output;
  double max_rel = 0, mean_rel = 0;
};

// Runs a procedure of the tiny golden case; `worst` gets the largest max abs error /
// max|ref| over its outputs (each output's line also gives the mean abs error / max|ref|),
// `errors` (if given) every output's.
void run_golden(const std::string& proc, graph::DType kv_dtype, bool hold_to_tolerance, double* worst,
                graph::DType weights_dtype = graph::DType::F32, std::vector<RelativeErrors>* errors = nullptr) {
  auto set = weights::WeightSet::bind(golden_file("tiny_weights.safetensors"));
  model::DeviceWeights weights(shared_context(), set, weights_dtype);
  const auto& cfg = weights.config();
  const auto& io = golden_file("tiny_io.safetensors");
  auto images = io.to_f32("images");
  stream::ProcedureSettings s;
  s.kv_dtype = kv_dtype;
  s.keyframe_stride = cfg.keyframe_stride;
  s.refresh = cfg.refresh;
  s.window = cfg.window_size;
  for (float v : io.to_f32("is_keyframe")) s.is_keyframe.push_back(int(v));
  for (float v : io.to_f32("keyframe_indices")) s.keyframe_indices.push_back(int(v));
  s.dense_outputs = true;
  const int64_t S = io.tensor("images").shape[0];
  auto out = stream::run_procedure(shared_context(), weights, proc, images, S, cfg.image_height, cfg.image_width, s);
  for (const auto& [name, got] : out) {
    const auto ref = io.to_f32(proc + "/" + name);
    auto cmp = compare(got, ref);
    double max_ref = 0, sum_err = 0;
    for (float x : ref) max_ref = std::max(max_ref, double(std::fabs(x)));
    for (size_t i = 0; i < std::min(got.size(), ref.size()); ++i) sum_err += std::fabs(double(got[i]) - ref[i]);
    const double mean_rel = ref.empty() || max_ref == 0 ? 0.0 : sum_err / double(ref.size()) / max_ref;
    std::printf("  %s/%-24s max abs %.3g  max rel %.3g  mean rel %.3g\n", proc.c_str(), name.c_str(), cmp.max_abs_err,
                cmp.max_rel_err, mean_rel);
    if (hold_to_tolerance) {
      EXPECT_TRUE(cmp.ok()) << cmp.describe(proc + "/" + name);
    }
    if (worst && max_ref > 0) *worst = std::max(*worst, cmp.max_abs_err / max_ref);
    if (errors && max_ref > 0)
      errors->push_back({name, cmp.max_abs_err / max_ref, mean_rel});
  }
}

TEST_P(ProcedureTest, MatchesGolden) { run_golden(GetParam(), graph::DType::F32, true, nullptr); }

class F16KvProcedureTest : public DeviceTest, public ::testing::WithParamInterface<const char*> {};

TEST_P(F16KvProcedureTest, ErrorReport) {
  LONGSTREAM_SKIP_WITHOUT_F16(ctx());
  double worst = 0;
  run_golden(GetParam(), graph::DType::F16, false, &worst);
  std::printf("  f16 K/V worst max abs / max|ref|: %.3g\n", worst);
  // Keys and values rounded to 11-bit mantissas: about 1e-3 of max expected; the bound
  // only catches a broken f16 path, and the lower one a path that is not f16 at all.
  EXPECT_LT(worst, 2e-2);
  EXPECT_GT(worst, 3e-5);
}

// Int8 K/V caches (per token and head scales) with f32 and with f16 weights, on the two
// procedures that have caches (full/ and batch_refresh/ have none: their outputs do not
// depend on --kv-dtype). The table in docs/numerics.md ("int8 K/V caches") comes from these
// lines. Each cached value is off by at most half its scale, 1/254 of its head's largest
// magnitude; measured worst 5e-3 of max|ref| through the network, held below 2e-2 (and
// above the float32 bound, which a path that did not quantise would meet).
class Int8KvProcedureTest : public DeviceTest,
                            public ::testing::WithParamInterface<std::tuple<const char*, graph::DType>> {};

TEST_P(Int8KvProcedureTest, ErrorReport) {
  LONGSTREAM_SKIP_WITHOUT_INT8(ctx());
  const auto [proc, weights_dtype] = GetParam();
  if (weights_dtype == graph::DType::F16) LONGSTREAM_SKIP_WITHOUT_F16(ctx());
  double worst = 0;
  run_golden(proc, graph::DType::I8, false, &worst, weights_dtype);
  std::printf("  int8 K/V, %s weights: worst max abs / max|ref| %.3g\n", graph::dtype_name(weights_dtype), worst);
  EXPECT_LT(worst, 2e-2);
  EXPECT_GT(worst, 3e-5);
}

INSTANTIATE_TEST_SUITE_P(Tiny, Int8KvProcedureTest,
                         ::testing::Combine(::testing::Values("stream_causal", "stream_window"),
                                            ::testing::Values(graph::DType::F32, graph::DType::F16)),
                         [](const auto& info) {
                           return std::string(std::get<0>(info.param)) + "_" + graph::dtype_name(std::get<1>(info.param)) +
                                  "_weights";
                         });

// The fusions switched against the device's default (lavapipe: fuse-qkv on, fuse-ln off),
// held to the same tolerance: the separate QK-norm + RoPE and ring_write passes, and the
// LayerNorm fused into the qkv and fc1 GEMMs.
class FusionProcedureTest : public DeviceTest,
                            public ::testing::WithParamInterface<std::tuple<const char*, const char*>> {};

TEST_P(FusionProcedureTest, MatchesGolden) {
  const auto [proc, kernels_value] = GetParam();
  vk::ScopedKernelPolicy kernels(ctx().device(), kernels_value);
  run_golden(proc, graph::DType::F32, true, nullptr);
}

// stream_window: anchor rows, the ring and its wrap, the aggregator's and the pose head's
// caches; full: every block in batch form.
INSTANTIATE_TEST_SUITE_P(Tiny, FusionProcedureTest,
                         ::testing::Values(std::tuple{"stream_window", "fuse-qkv=off"},
                                           std::tuple{"stream_window", "fuse-ln=on"}, std::tuple{"full", "fuse-ln=on"}),
                         [](const auto& info) {
                           std::string name = std::string(std::get<0>(info.param)) + "_" + std::get<1>(info.param);
                           for (char& ch : name)
                             if (ch == '-' || ch == '=') ch = '_';
                           return name;
                         });

// (procedure, kernels): the emulated fragments, and the real ones where the device has them.
class CoopmatGemmProcedureTest : public DeviceTest,
                                 public ::testing::WithParamInterface<std::tuple<const char*, const char*>> {};

TEST_P(CoopmatGemmProcedureTest, ErrorReport) {
  const auto [proc, kernels_value] = GetParam();
  LONGSTREAM_SKIP_WITHOUT_F16(ctx());
  if (std::string(kernels_value) == "gemm=coopmat") LONGSTREAM_SKIP_WITHOUT_COOPMAT(ctx());
  vk::ScopedKernelPolicy kernels(ctx().device(), kernels_value);
  double worst = 0;
  run_golden(proc, graph::DType::F32, false, &worst);
  std::printf("  coopmat-emulated GEMM worst max abs / max|ref|: %.3g\n", worst);
  // Every GEMM input rounded to f16 (f32 weights included): about f16-weight errors
  // (1e-3 of max, docs/numerics.md); the bounds catch a broken path or one that is not f16.
  EXPECT_LT(worst, 2e-2);
  EXPECT_GT(worst, 3e-5);
}

// Two of the four (one batch, one streaming) keep the CI time down; `longstream verify
// --kernels gemm=coopmat-emulated` runs all four (docs/numerics.md).
INSTANTIATE_TEST_SUITE_P(Tiny, CoopmatGemmProcedureTest,
                         ::testing::Combine(::testing::Values("full", "stream_window"),
                                            ::testing::Values("gemm=coopmat-emulated", "gemm=coopmat")),
                         [](const auto& info) {
                           return std::string(std::get<0>(info.param)) +
                                  (std::string(std::get<1>(info.param)) == "gemm=coopmat" ? "_real" : "_emulated");
                         });

class FlashEmulatedProcedureTest : public DeviceTest, public ::testing::WithParamInterface<const char*> {};

TEST_P(FlashEmulatedProcedureTest, ErrorReport) {
  LONGSTREAM_SKIP_WITHOUT_F16(ctx());
  vk::ScopedKernelPolicy kernels(ctx().device(), "attention=flash-emulated");
  double worst = 0;
  run_golden(GetParam(), graph::DType::F32, false, &worst);
  std::printf("  flash attention (emulated) worst max abs / max|ref|: %.3g\n", worst);
  // Attention inputs rounded to 11-bit mantissas (unit roundoff 4.9e-4): below 1e-3 of max
  // measured (docs/numerics.md); 5e-3 catches a broken kernel, 3e-5 one that is not f16.
  EXPECT_LT(worst, 5e-3);
  EXPECT_GT(worst, 3e-5);
}

// full/ (batch attention over every frame) and stream_window/ (KV rings with the anchor
// and window pieces, the pose head's frame table); the other two repeat these paths.
INSTANTIATE_TEST_SUITE_P(Tiny, FlashEmulatedProcedureTest, ::testing::Values("full", "stream_window"), StringParamName());

// Int8 weights (per-channel codes of every linear and conv matrix but the embeddings and
// the heads' last layers), K/V f32 or f16: each output's max and mean |x - ref| / max|ref|
// (the table in docs/numerics.md). Bounds: 0.1 max and 0.05 mean, about 1.7x the worst
// measured on lavapipe (5.8e-2, rel_pose_enc of batch_refresh; 3.2e-2, the streamed scale
// factor, one value); the lower bound catches a path that is not int8 at all. The batch
// procedures have no cache, so they run with f32 K/V only.
class Int8WeightsProcedureTest : public DeviceTest,
                                 public ::testing::WithParamInterface<std::tuple<const char*, graph::DType>> {};

TEST_P(Int8WeightsProcedureTest, WithinTheStatedBound) {
  const auto [proc, kv_dtype] = GetParam();
  LONGSTREAM_SKIP_WITHOUT_INT8(ctx());
  if (kv_dtype == graph::DType::F16) LONGSTREAM_SKIP_WITHOUT_F16(ctx());
  std::vector<RelativeErrors> errors;
  double worst = 0;
  run_golden(proc, kv_dtype, false, &worst, graph::DType::I8, &errors);
  double worst_mean = 0;
  for (const auto& e : errors) {
    std::printf("  | %s | %s | %.2g | %.2g |\n", proc, e.output.c_str(), e.max_rel, e.mean_rel);
    EXPECT_LT(e.max_rel, kInt8MaxRelative) << e.output;
    EXPECT_LT(e.mean_rel, kInt8MeanRelative) << e.output;
    worst_mean = std::max(worst_mean, e.mean_rel);
  }
  std::printf("  int8 weights, %s K/V: worst max %.3g, worst mean %.3g (of max|ref|)\n", graph::dtype_name(kv_dtype), worst,
              worst_mean);
  EXPECT_GT(worst, 3e-5);
}

INSTANTIATE_TEST_SUITE_P(Tiny, Int8WeightsProcedureTest,
                         ::testing::Values(std::tuple{"full", graph::DType::F32},
                                           std::tuple{"batch_refresh", graph::DType::F32},
                                           std::tuple{"stream_causal", graph::DType::F32},
                                           std::tuple{"stream_causal", graph::DType::F16},
                                           std::tuple{"stream_window", graph::DType::F32},
                                           std::tuple{"stream_window", graph::DType::F16},
                                           // int8 weights with int8 K/V: both quantisations at once
                                           std::tuple{"stream_causal", graph::DType::I8},
                                           std::tuple{"stream_window", graph::DType::I8}),
                         [](const auto& info) {
                           return std::string(std::get<0>(info.param)) + "_kv_" + graph::dtype_name(std::get<1>(info.param));
                         });

INSTANTIATE_TEST_SUITE_P(Tiny, F16KvProcedureTest, ::testing::Values("stream_causal", "stream_window"), StringParamName());

INSTANTIATE_TEST_SUITE_P(Tiny, ProcedureTest, ::testing::Values("full", "batch_refresh", "stream_causal", "stream_window"),
                         StringParamName());

}  // namespace
}  // namespace longstream::testing
