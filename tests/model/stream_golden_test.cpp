// The four inference procedures of the tiny golden case (full/, batch_refresh/,
// stream_causal/, stream_window/) against the official outputs, at the README
// section 10 tolerance |x - ref| <= 3e-5 max|ref| + 3e-5 |ref|.
#include <cstdio>

#include "engine/stream/procedures.hpp"
#include "engine/weights/weight_set.hpp"
#include "tests/support/compare.hpp"
#include "tests/support/device_fixture.hpp"
#include "tests/support/golden.hpp"

namespace longstream::testing {
namespace {

class ProcedureTest : public DeviceTest, public ::testing::WithParamInterface<const char*> {};

TEST_P(ProcedureTest, MatchesGolden) {
  const std::string proc = GetParam();
  auto set = weights::WeightSet::bind(golden_file("tiny_weights.safetensors"));
  model::DeviceWeights weights(shared_context(), set, graph::DType::F32);
  const auto& cfg = weights.config();
  const auto& io = golden_file("tiny_io.safetensors");
  auto images = io.to_f32("images");
  stream::ProcedureSettings s;
  s.keyframe_stride = cfg.keyframe_stride;
  s.refresh = cfg.refresh;
  s.window = cfg.window_size;
  for (float v : io.to_f32("is_keyframe")) s.is_keyframe.push_back(int(v));
  for (float v : io.to_f32("keyframe_indices")) s.keyframe_indices.push_back(int(v));
  s.dense_outputs = true;
  const int64_t S = io.tensor("images").shape[0];
  auto out = stream::run_procedure(shared_context(), weights, proc, images, S, cfg.image_height, cfg.image_width, s);
  for (const auto& [name, got] : out) {
    auto cmp = compare(got, io.to_f32(proc + "/" + name));
    std::printf("  %s/%-24s max abs %.3g  max rel %.3g\n", proc.c_str(), name.c_str(), cmp.max_abs_err, cmp.max_rel_err);
    EXPECT_TRUE(cmp.ok()) << cmp.describe(proc + "/" + name);
  }
}

INSTANTIATE_TEST_SUITE_P(Tiny, ProcedureTest, ::testing::Values("full", "batch_refresh", "stream_causal", "stream_window"));

}  // namespace
}  // namespace longstream::testing
