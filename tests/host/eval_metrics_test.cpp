// SVD, Umeyama alignment, RPE, k-d tree, voxel filter and trajectory readers.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <random>

#include "engine/eval/kd_tree.hpp"
#include "engine/eval/point_cloud_metrics.hpp"
#include "engine/eval/svd3.hpp"
#include "engine/eval/trajectory_files.hpp"
#include "engine/eval/trajectory_metrics.hpp"
#include "engine/pose/rotation.hpp"
#include "tests/support/golden.hpp"

namespace {

using namespace longstream::eval;

Mat3d random_rotation(std::mt19937& rng) {
  std::normal_distribution<double> n;
  longstream::pose::QuatT<double> q{n(rng), n(rng), n(rng), n(rng)};
  return longstream::pose::quat_to_mat(q);
}

void check_svd(const Mat3d& A, double tol) {
  const Svd3 s = svd3(A);
  EXPECT_GE(s.S[0], s.S[1]);
  EXPECT_GE(s.S[1], s.S[2]);
  EXPECT_GE(s.S[2], 0.0);
  double scale = 0;
  for (double v : A) scale = std::max(scale, std::fabs(v));
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) {
      double v = 0, uu = 0, vv = 0;
      for (int k = 0; k < 3; ++k) {
        v += s.U[3 * r + k] * s.S[k] * s.V[3 * c + k];
        uu += s.U[3 * k + r] * s.U[3 * k + c];
        vv += s.V[3 * k + r] * s.V[3 * k + c];
      }
      EXPECT_NEAR(v, A[3 * r + c], tol * std::max(scale, 1.0));
      EXPECT_NEAR(uu, r == c ? 1.0 : 0.0, tol);
      EXPECT_NEAR(vv, r == c ? 1.0 : 0.0, tol);
    }
}

TEST(EvalSvd, RandomFullRankAndDegenerate) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-2, 2);
  for (int trial = 0; trial < 500; ++trial) {
    Mat3d A;
    for (double& v : A) v = u(rng);
    check_svd(A, 1e-13);
  }
  check_svd({0, 0, 0, 0, 0, 0, 0, 0, 0}, 1e-15);
  check_svd({1, 2, 3, 2, 4, 6, -1, -2, -3}, 1e-13);          // rank 1
  check_svd({1, 0, 0, 0, 1, 0, 0, 0, 0}, 1e-15);             // rank 2
  check_svd({2, 0, 0, 0, 2, 0, 0, 0, 2}, 1e-15);             // repeated values
  check_svd({1e-9, 3, 0, 0, 0, 1e-9, 0, 0, 0}, 1e-13);
}

TEST(EvalAlignment, RecoversAKnownSimilarity) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-5, 5);
  Similarity truth;
  truth.R = random_rotation(rng);
  truth.scale = 2.5;
  truth.t = {1, -2, 3};
  std::vector<Vec3d> src(30), dst(30);
  for (size_t i = 0; i < src.size(); ++i) {
    src[i] = {u(rng), u(rng), u(rng)};
    dst[i] = truth.apply(src[i]);
  }
  const AteResult r = absolute_trajectory_error(src, dst, true);
  EXPECT_NEAR(r.alignment.scale, 2.5, 1e-12);
  for (int i = 0; i < 9; ++i) EXPECT_NEAR(r.alignment.R[i], truth.R[i], 1e-12);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(r.alignment.t[i], truth.t[i], 1e-11);
  EXPECT_LT(r.error.rmse, 1e-11);
  // SE(3): scale fixed at 1, so the error is now large.
  const AteResult se3 = absolute_trajectory_error(src, dst, false);
  EXPECT_EQ(se3.alignment.scale, 1.0);
  EXPECT_GT(se3.error.rmse, 1.0);
}

TEST(EvalAlignment, ReflectionIsAvoidedAndFewPairsGiveIdentity) {
  // A mirrored planar set: the best rotation has det +1 (S = diag(1, 1, -1) applied).
  std::vector<Vec3d> src{{1, 0, 0}, {0, 1, 0}, {-1, 0, 0}, {0, -2, 0}};
  std::vector<Vec3d> dst{{-1, 0, 0}, {0, 1, 0}, {1, 0, 0}, {0, -2, 0}};
  const Similarity s = align_umeyama(src, dst, true);
  EXPECT_NEAR(det3(s.R), 1.0, 1e-12);
  const std::vector<Vec3d> two{{0, 0, 0}, {1, 1, 1}};
  const Similarity id = align_umeyama(two, two, true);
  EXPECT_EQ(id.scale, 1.0);
  EXPECT_EQ(id.R[0], 1.0);
  EXPECT_EQ(id.t[0], 0.0);
  EXPECT_THROW(align_umeyama(src, two, true), std::invalid_argument);
}

TEST(EvalStats, MedianLikeNumpy) {
  const ErrorStats even = error_stats({4, 1, 3, 2});
  EXPECT_EQ(even.median, 2.5);
  EXPECT_EQ(even.mean, 2.5);
  EXPECT_DOUBLE_EQ(even.rmse, std::sqrt(7.5));
  EXPECT_EQ(even.max, 4);
  EXPECT_EQ(error_stats({5, 1, 3}).median, 3);
}

TEST(EvalRpe, ZeroForASimilarCopyAndKnownForAPerturbation) {
  std::mt19937 rng(5);
  std::vector<PoseC2W> gt(10), pred(10);
  Similarity s;
  s.R = random_rotation(rng);
  s.scale = 2.0;
  s.t = {0.5, 0.1, -3};
  for (int i = 0; i < 10; ++i) {
    gt[i].R = random_rotation(rng);
    gt[i].position = {0.3 * i, 0.01 * i * i, -0.2 * i};
    // pred = s^-1 * gt: rotation R_s^T R, position R_s^T (p - t) / scale.
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) {
        double v = 0;
        for (int k = 0; k < 3; ++k) v += s.R[3 * k + r] * gt[i].R[3 * k + c];
        pred[i].R[3 * r + c] = v;
      }
      double p = 0;
      for (int k = 0; k < 3; ++k) p += s.R[3 * k + r] * (gt[i].position[k] - s.t[k]);
      pred[i].position[r] = p / s.scale;
    }
  }
  const RpeResult zero = relative_pose_error(pred, gt, s);
  EXPECT_EQ(zero.translation.count, 9u);
  EXPECT_LT(zero.translation.rmse, 1e-12);
  EXPECT_LT(zero.rotation_deg.rmse, 1e-5);  // acos near 1 amplifies rounding
  // Shift one ground-truth position by 0.1 along x in its own frame: two pairs see it.
  auto moved = gt;
  for (int k = 0; k < 3; ++k) moved[4].position[k] += 0.1 * gt[4].R[3 * k];
  const RpeResult r = relative_pose_error(pred, moved, s);
  EXPECT_NEAR(r.translation.max, 0.1, 1e-9);
  EXPECT_NEAR(r.translation.mean, 0.2 / 9, 1e-9);
}

TEST(EvalKdTree, AgreesWithBruteForce) {
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> u(-3, 3);
  std::vector<Point3d> pts(5000), queries(700);
  for (auto& p : pts) p = {u(rng), u(rng), u(rng)};
  for (int i = 0; i < 50; ++i) pts.push_back(pts[i]);  // duplicates
  for (auto& q : queries) q = {u(rng) * 1.5, u(rng), u(rng)};
  const KdTree3 tree(pts);
  for (const auto& q : queries) {
    double best = INFINITY;
    for (const auto& p : pts) {
      const double dx = q[0] - p[0], dy = q[1] - p[1], dz = q[2] - p[2];
      best = std::min(best, dx * dx + dy * dy + dz * dz);
    }
    EXPECT_EQ(tree.nearest_squared(q), best);
  }
  // The large-cloud path of nearest_distances uses the tree and gives the same values.
  const auto d = nearest_distances(queries, pts);
  for (size_t i = 0; i < queries.size(); ++i) EXPECT_EQ(d[i], std::sqrt(tree.nearest_squared(queries[i])));
}

TEST(EvalPointClouds, VoxelFilterKeepsFirstPointPerCellInOrder) {
  const std::vector<Point3d> pts{{0.05, 0, 0}, {0.5, 0, 0}, {0.15, 0.1, 0}, {-0.05, 0, 0}, {0.55, 0.1, 0.1}};
  const auto kept = voxel_filter(pts, 0.2);
  ASSERT_EQ(kept.size(), 3u);  // cells (0,0,0), (2,0,0), (-1,0,0)
  EXPECT_EQ(kept[0][0], 0.05);
  EXPECT_EQ(kept[1][0], 0.5);
  EXPECT_EQ(kept[2][0], -0.05);
}

TEST(EvalPointClouds, VoxelFilterOfHugeCoordinatesIsDefined) {
  // Cells beyond the int64 range all become INT64_MIN (NumPy's astype on x86-64): the
  // three far points share one cell, the first of them kept; no undefined cast.
  const std::vector<Point3d> pts{{1e30, 0, 0}, {0, 0, 0}, {-1e30, 0, 0}, {2e30, 0, 0}};
  const auto kept = voxel_filter(pts, 0.05);
  ASSERT_EQ(kept.size(), 2u);
  EXPECT_EQ(kept[0][0], 1e30);
  EXPECT_EQ(kept[1][0], 0);
}

TEST(EvalPointClouds, NonFiniteDroppedSubsetOnlyAboveLimit) {
  std::vector<Point3d> pts{{0, 0, 0}, {NAN, 0, 0}, {1, 1, 1}, {0, INFINITY, 0}};
  EXPECT_EQ(prepare_point_cloud(pts, std::nullopt, std::nullopt, 0).size(), 2u);
  EXPECT_EQ(prepare_point_cloud(pts, 2, std::nullopt, 0).size(), 2u);
  std::vector<Point3d> many(100);
  for (size_t i = 0; i < many.size(); ++i) many[i] = {double(i), 0, 0};
  const auto sub = random_subset(many, 10, 1);
  ASSERT_EQ(sub.size(), 10u);
  EXPECT_EQ(sub, random_subset(many, 10, 1));  // deterministic
  std::vector<double> xs;
  for (auto& p : sub) xs.push_back(p[0]);
  std::sort(xs.begin(), xs.end());
  EXPECT_TRUE(std::adjacent_find(xs.begin(), xs.end()) == xs.end());  // without replacement
  EXPECT_FALSE(chamfer_and_f1(std::vector<Point3d>{}, many).has_value());
}

TEST(EvalPointClouds, ChamferOfShiftedCopy) {
  std::vector<Point3d> a, b;
  for (int i = 0; i < 10; ++i) {
    a.push_back({double(i), 0, 0});
    b.push_back({double(i), 0.3, 0});
  }
  const auto m = chamfer_and_f1(a, b, {});
  ASSERT_TRUE(m);
  EXPECT_DOUBLE_EQ(m->acc, 0.3);
  EXPECT_DOUBLE_EQ(m->cd, 0.6);
  EXPECT_EQ(m->f1, 0.0);  // 0.3 > 0.25
  PointCloudOptions loose;
  loose.threshold = 0.5;
  EXPECT_EQ(chamfer_and_f1(a, b, loose)->f1, 1.0);
}

TEST(EvalTrajectoryFiles, ReadsAllFormats) {
  const std::string dir = longstream::testing::temp_dir("traj");
  {
    std::ofstream(dir + "/w2c.txt") << "# w2c\n0 1.0 0.0 0.0 0.0 1.0 0.0 0.0 0.0 1.0 1.0 2.0 3.0\n"
                                       "5 0.0 -1.0 0.0 1.0 0.0 0.0 0.0 0.0 1.0 1.0 0.0 0.0\n";
    std::ofstream(dir + "/kitti.txt") << "1 0 0 4 0 1 0 5 0 0 1 6\n\n1 0 0 7 0 1 0 8 0 0 1 9\n";
    std::ofstream(dir + "/tum.txt") << "0.5 1 2 3 0 0 0.7071067811865476 0.7071067811865476\n";
    std::ofstream(dir + "/bad.txt") << "1 2 3\n";
    std::ofstream(dir + "/nan.txt") << "1 0 0 4 0 1 0 5 0 0 1 x\n";
  }
  const auto w = read_trajectory(dir + "/w2c.txt", TrajectoryFormat::W2C);
  ASSERT_EQ(w.size(), 2u);
  EXPECT_EQ(w[1].index, 5);
  EXPECT_EQ(w[0].c2w.position, (Vec3d{-1, -2, -3}));
  // R = Rz(-90) as w2c: the centre is -R^T t = -(0, -1, 0)... R^T t = (0*1 + 1*0, -1*1, 0).
  EXPECT_EQ(w[1].c2w.position, (Vec3d{0, 1, 0}));
  const auto k = read_trajectory(dir + "/kitti.txt", TrajectoryFormat::Kitti);
  ASSERT_EQ(k.size(), 2u);
  EXPECT_EQ(k[1].index, 1);
  EXPECT_EQ(k[1].c2w.position, (Vec3d{7, 8, 9}));
  const auto t = read_trajectory(dir + "/tum.txt", TrajectoryFormat::Tum);
  ASSERT_EQ(t.size(), 1u);
  EXPECT_EQ(t[0].timestamp, 0.5);
  EXPECT_NEAR(t[0].c2w.R[1], -1.0, 1e-15);  // Rz(90)
  EXPECT_THROW(read_trajectory(dir + "/bad.txt", TrajectoryFormat::Kitti), std::runtime_error);
  EXPECT_THROW(read_trajectory(dir + "/nan.txt", TrajectoryFormat::Kitti), std::runtime_error);
  EXPECT_THROW(read_trajectory(dir + "/missing.txt", TrajectoryFormat::Tum), std::runtime_error);
  EXPECT_THROW(parse_trajectory_format("csv"), std::invalid_argument);
}

}  // namespace
