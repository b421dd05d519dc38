// add, mul (with broadcast), copy, slice and concat along the token axis, channel placement.
#include "graph/ops/copy.hpp"
#include "graph/ops/elementwise.hpp"
#include "tests/ops/op_harness.hpp"
#include "tests/reference/ops_reference.hpp"

namespace longstream::testing {
namespace {

using graph::Shape;
namespace ops = graph::ops;

struct Shape2 {
  int64_t rows, cols;
};
const Shape2 kShapes[] = {{1, 1}, {1, 7}, {5, 1}, {3, 257}, {17, 31}, {407, 64}};

class ElementwiseTest : public DeviceTest, public ::testing::WithParamInterface<Shape2> {};

TEST_P(ElementwiseTest, AddMulAndBroadcast) {
  auto [R, C] = GetParam();
  auto a = random_values(size_t(R * C), 1), b = random_values(size_t(R * C), 2), v = random_values(size_t(C), 3);
  OpRun run(ctx());
  auto ta = run.input(Shape{R, C}, a), tb = run.input(Shape{R, C}, b), tv = run.input(Shape{C}, v);
  auto out = run.run({ops::add(run.graph(), ta, tb), ops::mul(run.graph(), ta, tb), ops::add(run.graph(), ta, tv),
                      ops::mul(run.graph(), ta, tv)});
  std::vector<float> sum(a.size()), prod(a.size()), bsum(a.size()), bprod(a.size());
  for (size_t i = 0; i < a.size(); ++i) {
    sum[i] = a[i] + b[i];
    prod[i] = a[i] * b[i];
    bsum[i] = a[i] + v[i % size_t(C)];
    bprod[i] = a[i] * v[i % size_t(C)];
  }
  EXPECT_TENSOR_NEAR(out[0], sum, 0, 0, "add");  // one rounding, as on the host
  EXPECT_TENSOR_NEAR(out[1], prod, 0, 0, "mul");
  EXPECT_TENSOR_NEAR(out[2], bsum, 0, 0, "add broadcast");
  EXPECT_TENSOR_NEAR(out[3], bprod, 0, 0, "mul broadcast");
}

TEST_P(ElementwiseTest, SliceConcatAndPlaceColumns) {
  auto [R, C] = GetParam();
  auto a = random_values(size_t(R * C), 4), b = random_values(size_t(2 * C), 5);
  OpRun run(ctx());
  auto ta = run.input(Shape{R, C}, a), tb = run.input(Shape{2, C}, b);
  int64_t begin = R / 3, count = R - R / 3;
  auto sliced = ops::slice_rows(run.graph(), ta, begin, count);
  auto joined = ops::concat_rows(run.graph(), {tb, ta, tb.rows(1, 1)});
  auto wide = run.graph().transient(Shape{R, 2 * C + 1});
  ops::place_columns(run.graph(), ta, wide, C + 1);
  ops::place_columns(run.graph(), ta, wide, 0);
  auto out = run.run({sliced, joined, wide});
  std::vector<float> expect_slice(a.begin() + begin * C, a.end());
  std::vector<float> expect_join(b);
  expect_join.insert(expect_join.end(), a.begin(), a.end());
  expect_join.insert(expect_join.end(), b.begin() + C, b.end());
  EXPECT_EQ(out[0], expect_slice);
  EXPECT_EQ(out[1], expect_join);
  for (int64_t r = 0; r < R; ++r)
    for (int64_t c = 0; c < C; ++c) {
      EXPECT_EQ(out[2][size_t(r * (2 * C + 1) + c)], a[size_t(r * C + c)]);
      EXPECT_EQ(out[2][size_t(r * (2 * C + 1) + C + 1 + c)], a[size_t(r * C + c)]);
    }
}

INSTANTIATE_TEST_SUITE_P(Shapes, ElementwiseTest, ::testing::ValuesIn(kShapes), [](const auto& info) {
  return std::to_string(info.param.rows) + "x" + std::to_string(info.param.cols);
});

TEST_F(DeviceTest, CopyConvertsBetweenF32AndF16) {
  LONGSTREAM_SKIP_WITHOUT_F16(ctx());
  auto a = round_to_half(random_values(37, 6));
  OpRun run(ctx());
  auto ta = run.input(Shape{37}, a);
  auto half = run.graph().transient(Shape{37}, graph::DType::F16);
  ops::copy(run.graph(), ta, half);
  auto back = ops::copy(run.graph(), half, run.graph().transient(Shape{37}));
  auto out = run.run({back, half});
  EXPECT_EQ(out[0], a);
  EXPECT_EQ(out[1], a);
}

}  // namespace
}  // namespace longstream::testing
