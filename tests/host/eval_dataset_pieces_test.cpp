// The pieces of the official dataset evaluation against hand computations: the
// evaluation grid (Python's half-to-even round), OpenCV's nearest resize, pooled depth
// metrics, true-inverse camera centres and GT-cloud unprojection with its budget.
#include <gtest/gtest.h>

#include <cmath>

#include "engine/eval/camera_centre.hpp"
#include "engine/eval/depth_metrics.hpp"
#include "engine/eval/eval_grid.hpp"
#include "engine/eval/gt_point_cloud.hpp"
#include "engine/random/numpy_generator.hpp"

namespace {

using namespace longstream::eval;

TEST(EvalGrid, LongEdgeRoundsHalfToEvenThenSnapsToPatches) {
  // 120 * 126 / 160 = 94.5 -> 94 (Python round), then 2 * ((2 * 47) // 14) * 7 = 84.
  const EvalGrid a = official_eval_grid(120, 160, 126);
  EXPECT_EQ(a.long_edge, (GridSize{94, 126}));
  EXPECT_EQ(a.snapped, (GridSize{84, 126}));
  // 96 * 126 / 200 = 60.48 -> 60 -> 56.
  const EvalGrid b = official_eval_grid(96, 200, 126);
  EXPECT_EQ(b.long_edge, (GridSize{60, 126}));
  EXPECT_EQ(b.snapped, (GridSize{56, 126}));
  // Square: halfh = int(3 * halfw / 4); 100 x 100 at 126: halfw 63 -> halfh 47.
  EXPECT_EQ(official_eval_grid(100, 100, 126).snapped, (GridSize{94, 126}));
  EXPECT_THROW(official_eval_grid(120, 160, 224), std::invalid_argument);
  EXPECT_THROW(official_eval_grid(1, 1000, 126), std::invalid_argument);  // snaps to 0 rows
}

TEST(EvalGrid, NearestResizeUsesOpenCvSourceIndices) {
  // 5 -> 3 columns: 1 / (3 / 5) = 1.666..., floor(x * that) = 0, 1, 3.
  Map2D<float> m{1, 5, {10, 11, 12, 13, 14}};
  EXPECT_EQ(resize_nearest(m, {1, 3}).values, (std::vector<float>{10, 11, 13}));
  // Up 2 -> 5: 1 / 2.5 = 0.4: 0, 0, 0, 1, 1.
  Map2D<float> n{1, 2, {1, 2}};
  EXPECT_EQ(resize_nearest(n, {1, 5}).values, (std::vector<float>{1, 1, 1, 2, 2}));
  // Rows too, and the result of two steps is not that of one.
  Map2D<uint8_t> col{5, 1, {0, 1, 2, 3, 4}};
  EXPECT_EQ(resize_nearest(resize_nearest(col, {3, 1}), {2, 1}).values, (std::vector<uint8_t>{0, 1}));
  EXPECT_EQ(resize_nearest(col, {2, 1}).values, (std::vector<uint8_t>{0, 2}));
}

TEST(DepthMetrics, PooledOverValidPixelsOfAllFrames) {
  DepthMetricsAccumulator acc(1.25);
  const float nan = std::nanf("");
  // Frame 1: gt 2, pred 2.2 (rel 0.1, ratio 1.1 hit); gt 0 (invalid); gt NaN (invalid);
  // gt 4 with pred 0 (rel 1, ratio 4e6, miss; a zero prediction stays valid).
  acc.add_frame({1, 4, {2.2f, 1, 1, 0}}, {1, 4, {2, 0, nan, 4}}, nullptr);
  // Frame 2: masked-out pixel, NaN prediction, gt 1 with pred 1.5 (rel 0.5, ratio 1.5 miss).
  Map2D<uint8_t> keep{1, 3, {0, 255, 1}};
  acc.add_frame({1, 3, {1, nan, 1.5f}}, {1, 3, {1, 1, 1}}, &keep);
  const auto m = acc.result();
  ASSERT_TRUE(m);
  EXPECT_EQ(m->num_valid_pixels, 3u);
  EXPECT_EQ(m->num_frames, 2u);
  EXPECT_NEAR(m->abs_rel, (double(2.2f - 2) / 2 + 1 + 0.5) / 3, 1e-15);
  EXPECT_DOUBLE_EQ(m->rel_delta, 1.0 / 3);
  EXPECT_FALSE(DepthMetricsAccumulator(1.25).result());
}

TEST(CameraCentre, TrueInverseNotTranspose) {
  // Orthonormal: -R^T t.
  const Mat3d R{0, -1, 0, 1, 0, 0, 0, 0, 1};
  const auto c = camera_centre_true_inverse(R, {1, 2, 3});
  ASSERT_TRUE(c);
  EXPECT_NEAR((*c)[0], -2, 1e-15);
  EXPECT_NEAR((*c)[1], 1, 1e-15);
  EXPECT_NEAR((*c)[2], -3, 1e-15);
  // Not orthonormal: R c = -t exactly, which -R^T t is not.
  const Mat3d S{2, 0, 0, 0, 1, 0.5, 0, 0, 4};
  const auto d = camera_centre_true_inverse(S, {2, 3, 8});
  ASSERT_TRUE(d);
  EXPECT_NEAR((*d)[0], -1, 1e-15);
  EXPECT_NEAR((*d)[2], -2, 1e-15);
  EXPECT_NEAR((*d)[1], -3 + 1, 1e-15);  // c1 + 0.5 c2 = -3
  EXPECT_FALSE(camera_centre_true_inverse(Mat3d{1, 0, 0, 1, 0, 0, 0, 0, 1}, {0, 0, 0}));
}

TEST(GtPointCloud, UnprojectsValidPixelsRowMajorIntoTheWorld) {
  // 2x2 depth; pixel (x=1, y=0) zero (invalid), (0, 1) masked.
  Map2D<float> depth{2, 2, {2, 0, 4, 8}};
  Map2D<uint8_t> keep{2, 2, {1, 1, 0, 1}};
  PinholeW2C cam;
  cam.fx = 2;
  cam.fy = 4;
  cam.cx = 0.5;
  cam.cy = 0.5;
  cam.R = {0, -1, 0, 1, 0, 0, 0, 0, 1};  // world -> camera
  cam.t = {1, 0, 0};
  const auto pts = depth_to_world_points(depth, &keep, cam);
  ASSERT_EQ(pts.size(), 6u);
  // (0, 0), z 2: p = (2 * -0.25, 2 * -0.125, 2) = (-0.5, -0.25, 2); world R^T (p - t):
  // p - t = (-1.5, -0.25, 2); R^T = [[0, 1, 0], [-1, 0, 0], [0, 0, 1]] -> (-0.25, 1.5, 2).
  EXPECT_FLOAT_EQ(pts[0], -0.25f);
  EXPECT_FLOAT_EQ(pts[1], 1.5f);
  EXPECT_FLOAT_EQ(pts[2], 2.f);
  // (1, 1), z 8: p = (8 * 0.25, 8 * 0.125, 8) = (2, 1, 8); p - t = (1, 1, 8) -> (1, -1, 8).
  EXPECT_FLOAT_EQ(pts[3], 1.f);
  EXPECT_FLOAT_EQ(pts[4], -1.f);
  EXPECT_FLOAT_EQ(pts[5], 8.f);
}

TEST(GtPointCloud, BudgetDrawsFromOneSharedGenerator) {
  // Budget 3: frame 1 (2 points) kept whole without a draw; frames 2 and 3 (5 points) each
  // keep default_rng(0).choice(5, 3) of the same generator, in its order.
  GtCloudBuilder b(3);
  auto frame = [](float base, int n) {
    std::vector<float> xyz;
    for (int i = 0; i < n; ++i) xyz.insert(xyz.end(), {base + float(i), 0, 0});
    return xyz;
  };
  b.add_frame(frame(0, 2));
  b.add_frame(frame(100, 5));
  b.add_frame(frame(200, 5));
  longstream::random::NumpyGenerator rng(0);
  const auto first = rng.choice_without_replacement(5, 3), second = rng.choice_without_replacement(5, 3);
  std::vector<float> x;
  for (size_t i = 0; i < b.points().size(); i += 3) x.push_back(b.points()[i]);
  std::vector<float> expected{0, 1};
  for (auto j : first) expected.push_back(100 + float(j));
  for (auto j : second) expected.push_back(200 + float(j));
  EXPECT_EQ(x, expected);
}

}  // namespace
