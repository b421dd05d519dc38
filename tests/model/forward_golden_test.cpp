// The batch forward of the tiny golden case on the device, stage by stage against the
// frame-0 traces of full/ and output by output against full/ (README section 10
// tolerance: |x - ref| <= 3e-5 max|ref| + 3e-5 |ref|).
#include <cstdio>

#include "engine/model/batch_forward.hpp"
#include "engine/weights/weight_set.hpp"
#include "tests/ops/layout.hpp"
#include "tests/support/compare.hpp"
#include "tests/support/device_fixture.hpp"
#include "tests/support/golden.hpp"

namespace longstream::testing {
namespace {

class TinyForward : public DeviceTest {
 protected:
  static void SetUpTestSuite() {
    const auto& file = golden_file("tiny_weights.safetensors");
    auto set = weights::WeightSet::bind(file);
    weights_ = std::make_unique<model::DeviceWeights>(shared_context(), set, graph::DType::F32);
    const auto& io = golden_file("tiny_io.safetensors");
    images_ = io.to_f32("images");
    auto kf = io.to_f32("is_keyframe"), ref = io.to_f32("keyframe_indices");
    for (size_t i = 0; i < kf.size(); ++i) {
      is_kf_.push_back(int(kf[i]));
      refs_.push_back(int(ref[i]));
    }
    const auto& cfg = weights_->config();
    forward_ = std::make_unique<model::BatchForward>(shared_context(), *weights_, int64_t(kf.size()), cfg.image_height,
                                                     cfg.image_width, model::BatchForwardOptions{.dense_outputs = false, .traces = true});
    forward_->run(images_, is_kf_, refs_);
  }
  static void TearDownTestSuite() {
    forward_.reset();
    weights_.reset();
  }
  static std::unique_ptr<model::DeviceWeights> weights_;
  static std::unique_ptr<model::BatchForward> forward_;
  static std::vector<float> images_;
  static std::vector<int> is_kf_, refs_;
};
std::unique_ptr<model::DeviceWeights> TinyForward::weights_;
std::unique_ptr<model::BatchForward> TinyForward::forward_;
std::vector<float> TinyForward::images_;
std::vector<int> TinyForward::is_kf_, TinyForward::refs_;

// Frame 0 rows of a traced [S * rows, C] tensor.
std::vector<float> frame0(const std::vector<float>& all, size_t count) {
  return std::vector<float>(all.begin(), all.begin() + long(count));
}

TEST_F(TinyForward, StagesMatchFrame0Traces) {
  const auto& io = golden_file("tiny_io.safetensors");
  const char* names[] = {"vit_patch_conv_tokens", "vit_tokens_in", "vit_block0_out", "vit_block1_out",
                         "vit_x_norm_patchtokens", "aggregator_tokens_in", "aggregator_layer04_out",
                         "aggregator_layer11_out", "aggregator_layer17_out", "aggregator_layer23_out",
                         "rel_pose_token_norm", "rel_pose_iter0", "rel_pose_iter1", "rel_pose_iter2", "rel_pose_iter3",
                         "scale_token_features_mean"};
  for (const char* n : names) {
    auto ref = io.to_f32(std::string("trace/") + n);
    auto got = frame0(forward_->read(std::string("trace/") + n), ref.size());
    auto cmp = compare(got, ref);
    std::printf("  %-28s max abs %.3g  max rel %.3g\n", n, cmp.max_abs_err, cmp.max_rel_err);
    EXPECT_TRUE(cmp.ok()) << cmp.describe(n);
  }
}

TEST_F(TinyForward, PoseAndScaleMatchFull) {
  const auto& io = golden_file("tiny_io.safetensors");
  for (const char* n : {"rel_pose_enc", "predicted_scale_factor"}) {
    auto cmp = compare(forward_->read(n), io.to_f32(std::string("full/") + n));
    std::printf("  full/%-22s max abs %.3g  max rel %.3g\n", n, cmp.max_abs_err, cmp.max_rel_err);
    EXPECT_TRUE(cmp.ok()) << cmp.describe(n);
  }
}

}  // namespace
}  // namespace longstream::testing

#include "engine/model/builtin_configs.hpp"
#include "engine/weights/safetensors.hpp"

namespace longstream::testing {
namespace {

// The built-in "tiny" architecture is the golden one (same manifest of keys and shapes).
TEST(BuiltinConfigs, TinyMatchesTheGoldenArchitecture) {
  auto golden = weights::config_from_weights(golden_file("tiny_weights.safetensors"));
  auto tiny = model::builtin_config("tiny");
  auto a = weights::weight_manifest(golden), b = weights::weight_manifest(tiny);
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].name, b[i].name);
    EXPECT_EQ(a[i].shape, b[i].shape) << a[i].name;
  }
  EXPECT_EQ(tiny.keyframe_stride, golden.keyframe_stride);
  EXPECT_EQ(tiny.refresh, golden.refresh);
  EXPECT_EQ(tiny.window_size, golden.window_size);
  EXPECT_THROW(model::builtin_config("/nonexistent.json"), std::invalid_argument);
}

}  // namespace
}  // namespace longstream::testing
