// DPT output activation: channel split, value activation times the device scale, confidence.
#include "graph/ops/dpt_activation.hpp"

#include <cmath>

#include "tests/ops/op_harness.hpp"
#include "tests/reference/ops_reference.hpp"

namespace longstream::testing {
namespace {

using graph::Shape;
namespace ops = graph::ops;

struct Split {
  std::vector<float> values, conf;
};

Split split_channels(const std::vector<float>& x, int64_t D) {
  Split s;
  for (size_t i = 0; i < x.size(); ++i) (int64_t(i % size_t(D)) == D - 1 ? s.conf : s.values).push_back(x[i]);
  return s;
}

TEST_F(DeviceTest, DptActivationSplitsActivatesAndScales) {
  for (int64_t D : {2, 4}) {
    for (int64_t pixels : {1, 37, 3920}) {
      const auto x = random_values(size_t(pixels * D), uint32_t(D * 1000 + pixels), 2.0f);
      const float scale = 1.7f;
      OpRun run(ctx());
      auto t = run.input(Shape{pixels, D}, x);
      auto s = run.input(Shape{1}, {scale});
      auto depth = ops::dpt_activation(run.graph(), t, ops::DptActivation::Exp, ops::DptActivation::ExpP1, s);
      auto points = ops::dpt_activation(run.graph(), t, ops::DptActivation::InvLog, ops::DptActivation::ExpP1);
      EXPECT_EQ(depth.values.shape, (Shape{pixels, D - 1}));
      EXPECT_EQ(depth.conf.shape, (Shape{pixels}));
      auto out = run.run({depth.values, depth.conf, points.values, points.conf});
      const Split in = split_channels(x, D);
      std::vector<float> scaled = reference::exp_act(in.values);
      for (float& v : scaled) v *= scale;
      const std::string label = "D=" + std::to_string(D) + " pixels=" + std::to_string(pixels);
      EXPECT_TENSOR_NEAR(out[0], scaled, 1e-7, 2e-6, "exp * scale " + label);
      EXPECT_TENSOR_NEAR(out[1], reference::expp1(in.conf), 1e-7, 1e-6, "expp1 " + label);
      // exp(|x|) - 1 in float32 cancels near 0: an absolute error of about one ulp of 1.
      const std::vector<float> inv_log = reference::inv_log(in.values);
      for (size_t i = 0; i < inv_log.size(); ++i)
        EXPECT_NEAR(out[2][i], inv_log[i], 2.5e-7 + 1e-6 * std::fabs(inv_log[i])) << "inv_log unscaled " << label;
      EXPECT_TENSOR_NEAR(out[3], reference::expp1(in.conf), 1e-7, 1e-6, "expp1 " + label);
    }
  }
}

TEST_F(DeviceTest, DptActivationKeepsLeadingDims) {
  OpRun run(ctx());
  auto t = run.input(Shape{2, 3, 5, 4}, random_values(120, 9));
  auto r = ops::dpt_activation(run.graph(), t, ops::DptActivation::Linear, ops::DptActivation::Linear);
  EXPECT_EQ(r.values.shape, (Shape{2, 3, 5, 3}));
  EXPECT_EQ(r.conf.shape, (Shape{2, 3, 5}));
  auto out = run.run({r.values, r.conf});
  const Split in = split_channels(random_values(120, 9), 4);
  EXPECT_TENSOR_NEAR(out[0], in.values, 0, 0, "linear values");
  EXPECT_TENSOR_NEAR(out[1], in.conf, 0, 0, "linear conf");
}

TEST(DptActivationNames, ConfigNamesAndBadInput) {
  EXPECT_EQ(ops::dpt_activation_from_name("inv_log"), ops::DptActivation::InvLog);
  EXPECT_EQ(ops::dpt_activation_from_name("exp"), ops::DptActivation::Exp);
  EXPECT_EQ(ops::dpt_activation_from_name("expp1"), ops::DptActivation::ExpP1);
  EXPECT_THROW(ops::dpt_activation_from_name("sigmoid"), std::invalid_argument);
}

}  // namespace
}  // namespace longstream::testing
