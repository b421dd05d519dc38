// Convolutions through the GEMM (implicit im2col, 1x1, patchify, transposed) with ReLU
// prologue and residual epilogues, bilinear upsampling, against the CHW reference.
#include <cmath>

#include "graph/ops/conv.hpp"
#include "graph/ops/pointwise.hpp"
#include "tests/ops/layout.hpp"
#include "tests/ops/op_harness.hpp"
#include "tests/reference/ops_reference.hpp"

namespace longstream::testing {
namespace {

using graph::Shape;
namespace ops = graph::ops;

struct ConvCase {
  int64_t H, W, cin, cout, k, stride, pad;
};
const ConvCase kConvCases[] = {
    {1, 1, 1, 1, 1, 1, 0},   {5, 7, 3, 5, 1, 1, 0},   {4, 5, 8, 16, 3, 1, 1},  {6, 19, 13, 7, 3, 1, 1},
    {11, 37, 16, 9, 3, 2, 1}, {2, 3, 64, 64, 3, 2, 1}, {1, 1, 5, 3, 3, 1, 1},   {28, 42, 3, 8, 14, 14, 0},
    {32, 40, 16, 32, 3, 1, 1},
};

class ConvTest : public DeviceTest, public ::testing::WithParamInterface<ConvCase> {};

TEST_P(ConvTest, Conv2dWithPrologueAndEpilogues) {
  auto c = GetParam();
  auto x = random_values(size_t(c.cin * c.H * c.W), 1);
  auto w = random_values(size_t(c.cout * c.cin * c.k * c.k), 2, 1.0f / std::sqrt(float(c.cin * c.k * c.k)));
  auto b = random_values(size_t(c.cout), 3, 0.1f);
  reference::MapShape in{size_t(c.cin), size_t(c.H), size_t(c.W)};
  auto ref = reference::conv2d(x, in, w, size_t(c.cout), size_t(c.k), size_t(c.k), b, size_t(c.stride), size_t(c.pad));
  auto ref_relu_in =
      reference::conv2d(reference::relu(x), in, w, size_t(c.cout), size_t(c.k), size_t(c.k), {}, size_t(c.stride), size_t(c.pad));
  const int64_t ho = int64_t(ref.shape.height), wo = int64_t(ref.shape.width);
  auto res = random_values(size_t(c.cout * ho * wo), 4);
  OpRun run(ctx());
  auto tx = run.input(Shape{c.H, c.W, c.cin}, chw_to_hwc(x, c.cin, c.H, c.W));
  auto tw = run.constant(Shape{c.cout, c.k, c.k, c.cin}, ops::reorder_conv_weight(w, c.cout, c.cin, c.k, c.k));
  auto tb = run.constant(Shape{c.cout}, b);
  auto tres = run.input(Shape{ho, wo, c.cout}, chw_to_hwc(res, c.cout, ho, wo));
  auto plain = ops::conv2d(run.graph(), tx, tw, tb, {.stride = c.stride, .pad = c.pad});
  auto rcu = ops::conv2d(run.graph(), tx, tw, {},
                         {.stride = c.stride, .pad = c.pad, .relu_input = true, .epilogue = ops::Epilogue::ReluResidual, .residual = tres});
  auto out = run.run({plain, rcu});
  std::vector<float> expect_rcu(ref_relu_in.data.size());
  for (size_t i = 0; i < expect_rcu.size(); ++i) expect_rcu[i] = ref_relu_in.data[i] + std::max(res[i], 0.0f);
  const double tol = 2e-6 * std::sqrt(double(c.cin * c.k * c.k)) + 1e-6;
  EXPECT_TENSOR_NEAR(hwc_to_chw(out[0], c.cout, ho, wo), ref.data, tol, tol, "conv2d");
  EXPECT_TENSOR_NEAR(hwc_to_chw(out[1], c.cout, ho, wo), expect_rcu, tol, tol, "conv2d relu-in, relu-residual");
}

INSTANTIATE_TEST_SUITE_P(Shapes, ConvTest, ::testing::ValuesIn(kConvCases), [](const auto& info) {
  const auto& c = info.param;
  return std::to_string(c.H) + "x" + std::to_string(c.W) + "x" + std::to_string(c.cin) + "_to_" + std::to_string(c.cout) +
         "_k" + std::to_string(c.k) + "s" + std::to_string(c.stride);
});

struct TransposeCase {
  int64_t H, W, cin, cout, s;
};
const TransposeCase kTransposeCases[] = {{1, 1, 1, 1, 2}, {4, 5, 16, 16, 4}, {3, 7, 5, 9, 2}, {11, 37, 8, 4, 4}};

class ConvTransposeTest : public DeviceTest, public ::testing::WithParamInterface<TransposeCase> {};

TEST_P(ConvTransposeTest, KernelEqualsStride) {
  auto c = GetParam();
  auto x = random_values(size_t(c.cin * c.H * c.W), 5);
  auto w = random_values(size_t(c.cin * c.cout * c.s * c.s), 6, 1.0f / std::sqrt(float(c.cin)));
  auto b = random_values(size_t(c.cout), 7, 0.1f);
  auto ref = reference::conv_transpose2d(x, {size_t(c.cin), size_t(c.H), size_t(c.W)}, w, size_t(c.cout), size_t(c.s), b,
                                         size_t(c.s));
  OpRun run(ctx());
  auto tx = run.input(Shape{c.H, c.W, c.cin}, chw_to_hwc(x, c.cin, c.H, c.W));
  auto tw = run.constant(Shape{c.s * c.s * c.cout, c.cin}, ops::reorder_conv_transpose_weight(w, c.cin, c.cout, c.s));
  auto tb = run.constant(Shape{c.cout}, b);
  auto out = run.run({ops::conv_transpose2d(run.graph(), tx, tw, tb, c.s)});
  const double tol = 2e-6 * std::sqrt(double(c.cin)) + 1e-6;
  EXPECT_TENSOR_NEAR(hwc_to_chw(out[0], c.cout, c.H * c.s, c.W * c.s), ref.data, tol, tol, "conv_transpose2d");
}

INSTANTIATE_TEST_SUITE_P(Shapes, ConvTransposeTest, ::testing::ValuesIn(kTransposeCases), [](const auto& info) {
  const auto& c = info.param;
  return std::to_string(c.H) + "x" + std::to_string(c.W) + "x" + std::to_string(c.cin) + "_s" + std::to_string(c.s);
});

struct UpCase {
  int64_t H, W, C, oh, ow;
};
// Integer and non-integer ratios (the DPT's 8h -> 14h step is x1.75), 1-sized edges.
const UpCase kUpCases[] = {{1, 1, 3, 1, 1}, {1, 1, 2, 3, 4}, {2, 3, 5, 1, 7}, {4, 5, 8, 8, 10}, {32, 40, 4, 56, 70}, {11, 37, 3, 22, 74}};

class UpsampleTest : public DeviceTest, public ::testing::WithParamInterface<UpCase> {};

TEST_P(UpsampleTest, BilinearAlignCorners) {
  auto c = GetParam();
  auto x = random_values(size_t(c.C * c.H * c.W), 8);
  auto ref = reference::bilinear_align_corners(x, {size_t(c.C), size_t(c.H), size_t(c.W)}, size_t(c.oh), size_t(c.ow));
  OpRun run(ctx());
  auto tx = run.input(Shape{c.H, c.W, c.C}, chw_to_hwc(x, c.C, c.H, c.W));
  auto out = run.run({ops::upsample_bilinear(run.graph(), tx, c.oh, c.ow)});
  EXPECT_TENSOR_NEAR(hwc_to_chw(out[0], c.C, c.oh, c.ow), ref.data, 2e-6, 2e-6, "bilinear");
}

INSTANTIATE_TEST_SUITE_P(Shapes, UpsampleTest, ::testing::ValuesIn(kUpCases), [](const auto& info) {
  const auto& c = info.param;
  return std::to_string(c.H) + "x" + std::to_string(c.W) + "_to_" + std::to_string(c.oh) + "x" + std::to_string(c.ow);
});

}  // namespace
}  // namespace longstream::testing
