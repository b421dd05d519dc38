// Quaternion <-> matrix conversions, intrinsics, keyframe schedule, unprojection.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <stdexcept>

#include "engine/pose/camera.hpp"
#include "engine/pose/keyframe_schedule.hpp"
#include "engine/pose/pose_chain.hpp"
#include "engine/pose/unproject.hpp"

namespace {

using namespace longstream::pose;

void expect_mat_near(const Mat3& a, const Mat3& b, float tol) {
  for (int i = 0; i < 9; ++i) EXPECT_NEAR(a[i], b[i], tol) << "element " << i;
}

TEST(PoseRotation, IdentityBothWays) {
  const Mat3 R = quat_to_mat(Quat{0, 0, 0, 1});
  expect_mat_near(R, identity3<float>(), 0);
  const Quat q = mat_to_quat(identity3<float>());
  EXPECT_EQ(q.x, 0.f);
  EXPECT_EQ(q.y, 0.f);
  EXPECT_EQ(q.z, 0.f);
  EXPECT_EQ(q.w, 1.f);
}

TEST(PoseRotation, QuarterTurnAboutZIsHamiltonScalarLast) {
  const float h = std::sqrt(0.5f);
  const Mat3 R = quat_to_mat(Quat{0, 0, h, h});
  // Rotating x onto y: R = [[0 -1 0] [1 0 0] [0 0 1]].
  expect_mat_near(R, Mat3{0, -1, 0, 1, 0, 0, 0, 0, 1}, 1e-6f);
  const Quat q = mat_to_quat(R);
  EXPECT_NEAR(q.z, h, 1e-6f);
  EXPECT_NEAR(q.w, h, 1e-6f);
}

TEST(PoseRotation, UnnormalisedQuaternionGivesARotation) {
  const Mat3 a = quat_to_mat(Quat{0.2f, -0.4f, 0.1f, 0.8f});
  const Mat3 b = quat_to_mat(Quat{0.6f, -1.2f, 0.3f, 2.4f});
  expect_mat_near(a, b, 1e-6f);
}

TEST(PoseRotation, HalfTurnsUseTheCandidateRows) {
  // 180 degrees about x, y, z: w = 0 and the vector part is the axis.
  Quat qx = mat_to_quat(Mat3{1, 0, 0, 0, -1, 0, 0, 0, -1});
  EXPECT_EQ(qx.x, 1.f);
  EXPECT_EQ(qx.y, 0.f);
  EXPECT_EQ(qx.z, 0.f);
  EXPECT_EQ(qx.w, 0.f);
  Quat qy = mat_to_quat(Mat3{-1, 0, 0, 0, 1, 0, 0, 0, -1});
  EXPECT_EQ(qy.y, 1.f);
  Quat qz = mat_to_quat(Mat3{-1, 0, 0, 0, -1, 0, 0, 0, 1});
  EXPECT_EQ(qz.z, 1.f);
  // 180 degrees about (1, 1, 0)/sqrt2: a_1 and a_2 tie, the first (x row) wins.
  Quat qd = mat_to_quat(Mat3{0, 1, 0, 1, 0, 0, 0, 0, -1});
  EXPECT_NEAR(qd.x, std::sqrt(0.5f), 1e-7f);
  EXPECT_NEAR(qd.y, std::sqrt(0.5f), 1e-7f);
  EXPECT_EQ(qd.z, 0.f);
  EXPECT_EQ(qd.w, 0.f);
  expect_mat_near(quat_to_mat(qd), Mat3{0, 1, 0, 1, 0, 0, 0, 0, -1}, 1e-6f);
}

TEST(PoseRotation, RoundTripsAndStandardisesSign) {
  std::mt19937 rng(7);
  std::normal_distribution<float> n(0.f, 1.f);
  for (int trial = 0; trial < 2000; ++trial) {
    Quat q{n(rng), n(rng), n(rng), n(rng)};
    const float norm = std::sqrt(q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w);
    q = {q.x / norm, q.y / norm, q.z / norm, q.w / norm};
    const Quat back = mat_to_quat(quat_to_mat(q));
    EXPECT_GE(back.w, 0.f);
    const float sign = q.w < 0 ? -1.f : 1.f;
    EXPECT_NEAR(back.x, sign * q.x, 2e-6f);
    EXPECT_NEAR(back.y, sign * q.y, 2e-6f);
    EXPECT_NEAR(back.z, sign * q.z, 2e-6f);
    EXPECT_NEAR(back.w, sign * q.w, 2e-6f);
  }
}

TEST(PoseRotation, DoubleInstantiationRoundTrips) {
  const QuatT<double> q{0.1, -0.7, 0.3, -0.5};  // w < 0: comes back negated
  const double norm = std::sqrt(0.01 + 0.49 + 0.09 + 0.25);
  const auto back = mat_to_quat(quat_to_mat(q));
  EXPECT_NEAR(back.x, -0.1 / norm, 1e-14);
  EXPECT_NEAR(back.y, 0.7 / norm, 1e-14);
  EXPECT_NEAR(back.z, -0.3 / norm, 1e-14);
  EXPECT_NEAR(back.w, 0.5 / norm, 1e-14);
}

TEST(PoseCamera, IntrinsicsFromFov) {
  PoseEncoding enc{0, 0, 0, 0, 0, 0, 1, 1.0f, 1.2f};
  const Intrinsics k = intrinsics_from_encoding(enc, 56, 70);
  EXPECT_FLOAT_EQ(k.fy, 28.f / std::tan(0.5f));
  EXPECT_FLOAT_EQ(k.fx, 35.f / std::tan(0.6f));
  EXPECT_EQ(k.cx, 35.f);
  EXPECT_EQ(k.cy, 28.f);
  const auto m = k.as_3x3();
  EXPECT_EQ(m[8], 1.f);
  EXPECT_EQ(m[1], 0.f);
}

TEST(PoseCamera, InvalidFovFallsBackToHalfTheLongSide) {
  const float nan = std::nanf("");
  for (float bad : {0.f, 5e-7f, -5e-7f, nan, INFINITY}) {
    PoseEncoding enc{0, 0, 0, 0, 0, 0, 1, bad, bad};
    const Intrinsics k = intrinsics_from_encoding(enc, 56, 70);
    EXPECT_NEAR(k.fx, 35.f, 1e-4f);  // f0 = max(H, W)/2
    EXPECT_NEAR(k.fy, 35.f, 1e-4f);
  }
}

TEST(PoseCamera, CenterAndInverse) {
  CameraW2C c;
  c.R = quat_to_mat(Quat{0.1f, 0.2f, -0.3f, 0.9f});
  c.t = {0.5f, -1.f, 2.f};
  const Vec3d center = camera_center(c);
  // c = -R^T t in float64 (R is only float32-orthogonal, so R c + t is ~1e-8, not 0).
  for (int i = 0; i < 3; ++i) {
    double s = 0;
    for (int k = 0; k < 3; ++k) s += double(c.R[3 * k + i]) * double(c.t[k]);
    EXPECT_NEAR(center[i], -s, 1e-15);
    double back = c.t[i];
    for (int k = 0; k < 3; ++k) back += double(c.R[3 * i + k]) * center[k];
    EXPECT_NEAR(back, 0.0, 1e-6);
  }
  const auto rows = c.as_3x4();
  const CameraW2C back = CameraW2C::from_3x4(rows.data());
  EXPECT_EQ(back.R, c.R);
  EXPECT_EQ(back.t, c.t);
}

TEST(PoseKeyframes, StrideEight) {
  KeyframeSchedule k(8);
  EXPECT_TRUE(k.is_keyframe(0));
  EXPECT_FALSE(k.is_keyframe(7));
  EXPECT_TRUE(k.is_keyframe(8));
  EXPECT_EQ(k.reference(0), 0);
  EXPECT_EQ(k.reference(1), 0);
  EXPECT_EQ(k.reference(8), 0);   // a keyframe references the previous keyframe
  EXPECT_EQ(k.reference(9), 8);
  EXPECT_EQ(k.reference(16), 8);
  EXPECT_EQ(k.reference(17), 16);
  EXPECT_THROW(KeyframeSchedule(0), std::invalid_argument);
}

TEST(PoseChainTest, ComposesAlongTheChain) {
  // Frame 1 = frame 0 moved: T_1 = T_rel * T_0.
  PoseChain chain;
  const float h = std::sqrt(0.5f);
  chain.add({1, 2, 3, 0, 0, 0, 1, 0.9f, 1.1f}, 0);
  const auto a1 = chain.add({0, 0, 1, 0, 0, h, h, 0.8f, 1.0f}, 0);
  // R_1 = Rz(90); t_1 = (0,0,1) + Rz(90)*(1,2,3) = (-2, 1, 4).
  EXPECT_NEAR(a1[0], -2.f, 1e-6f);
  EXPECT_NEAR(a1[1], 1.f, 1e-6f);
  EXPECT_NEAR(a1[2], 4.f, 1e-6f);
  EXPECT_NEAR(a1[5], h, 1e-6f);
  EXPECT_NEAR(a1[6], h, 1e-6f);
  EXPECT_EQ(a1[7], 0.8f);  // fov copied, not composed
  EXPECT_THROW(chain.add({0, 0, 0, 0, 0, 0, 1, 1, 1}, 2), std::invalid_argument);
  EXPECT_THROW(chain.add({0, 0, 0, 0, 0, 0, 1, 1, 1}, -1), std::invalid_argument);
}

TEST(PoseUnproject, DepthPointsProjectBackToTheirPixels) {
  const int H = 4, W = 5;
  std::vector<float> depth(H * W);
  for (int i = 0; i < H * W; ++i) depth[i] = 1.f + 0.25f * float(i);
  Intrinsics K{6.f, 5.f, 2.5f, 2.f};
  CameraW2C c;
  c.R = quat_to_mat(Quat{0.2f, -0.1f, 0.05f, 0.97f});
  c.t = {0.3f, -0.2f, 1.5f};
  const auto world = unproject_depth_to_world(depth, H, W, K, c);
  ASSERT_EQ(world.size(), size_t(H * W * 3));
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u) {
      const float* X = &world[3 * (v * W + u)];
      float cam[3];
      for (int i = 0; i < 3; ++i) cam[i] = c.R[3 * i] * X[0] + c.R[3 * i + 1] * X[1] + c.R[3 * i + 2] * X[2] + c.t[i];
      EXPECT_NEAR(cam[2], depth[v * W + u], 1e-5f);
      EXPECT_NEAR(K.fx * cam[0] / cam[2] + K.cx, float(u), 1e-4f);  // integer pixel, no +0.5
      EXPECT_NEAR(K.fy * cam[1] / cam[2] + K.cy, float(v), 1e-4f);
    }
  // The point-head route maps the same camera points to the same world points.
  std::vector<float> cam_pts;
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u) {
      const float d = depth[v * W + u];
      cam_pts.insert(cam_pts.end(), {(float(u) - K.cx) * d / K.fx, (float(v) - K.cy) * d / K.fy, d});
    }
  const auto world2 = camera_points_to_world(cam_pts, c);
  for (size_t i = 0; i < world.size(); ++i) EXPECT_NEAR(world2[i], world[i], 2e-6f);
  EXPECT_THROW(unproject_depth_to_world(depth, H + 1, W, K, c), std::invalid_argument);
}

}  // namespace
