// Streaming sessions of the tiny golden case (stream_causal/, stream_window/) against
// the official outputs, with the README section 10 tolerance.
#include <cstdio>

#include "engine/model/device_weights.hpp"
#include "engine/stream/stream_session.hpp"
#include "engine/weights/weight_set.hpp"
#include "tests/support/compare.hpp"
#include "tests/support/device_fixture.hpp"
#include "tests/support/golden.hpp"

namespace longstream::testing {
namespace {

struct GoldenRun {
  std::vector<float> rel, ext, intr, scale_last;
};

GoldenRun stream_tiny(stream::AttentionMode mode) {
  const auto& file = golden_file("tiny_weights.safetensors");
  auto set = weights::WeightSet::bind(file);
  model::DeviceWeights weights(shared_context(), set, graph::DType::F32);
  const auto& cfg = weights.config();
  const auto& io = golden_file("tiny_io.safetensors");
  auto images = io.to_f32("images");
  const int64_t S = io.tensor("images").shape[0], frame = 3 * int64_t(cfg.image_height) * cfg.image_width;
  stream::StreamOptions o;
  o.mode = mode;
  o.window = cfg.window_size;
  o.keyframe_stride = cfg.keyframe_stride;
  o.refresh = cfg.refresh;
  o.dense_outputs = false;
  stream::StreamSession session(shared_context(), weights, cfg.image_height, cfg.image_width, o);
  GoldenRun r;
  for (int64_t s = 0; s < S; ++s) {
    auto f = session.feed(std::span<const float>(images).subspan(size_t(s * frame), size_t(frame)));
    r.rel.insert(r.rel.end(), f.rel_pose_enc.begin(), f.rel_pose_enc.end());
    auto e = f.w2c.as_3x4();
    r.ext.insert(r.ext.end(), e.begin(), e.end());
    auto k = f.intrinsics.as_3x3();
    r.intr.insert(r.intr.end(), k.begin(), k.end());
    r.scale_last = {f.scale};
  }
  return r;
}

void expect_matches(const GoldenRun& r, const std::string& prefix) {
  const auto& io = golden_file("tiny_io.safetensors");
  const std::pair<const char*, const std::vector<float>*> outs[] = {
      {"rel_pose_enc", &r.rel}, {"extrinsics_w2c", &r.ext}, {"intrinsics", &r.intr}, {"predicted_scale_factor", &r.scale_last}};
  for (const auto& [name, got] : outs) {
    auto cmp = compare(*got, io.to_f32(prefix + name));
    std::printf("  %s%-24s max abs %.3g  max rel %.3g\n", prefix.c_str(), name, cmp.max_abs_err, cmp.max_rel_err);
    EXPECT_TRUE(cmp.ok()) << cmp.describe(prefix + name);
  }
}

TEST_F(DeviceTest, StreamCausalMatchesGolden) { expect_matches(stream_tiny(stream::AttentionMode::Causal), "stream_causal/"); }
TEST_F(DeviceTest, StreamWindowMatchesGolden) { expect_matches(stream_tiny(stream::AttentionMode::Window), "stream_window/"); }

}  // namespace
}  // namespace longstream::testing
