#include <cmath>

#include <gtest/gtest.h>

#include "artvs/core/geometry.h"
#include "artvs/core/random.h"

using namespace artvs;

TEST(Geometry, ExpOfZeroIsIdentity) {
  const Pose T = expSE3(Twist::Zero());
  EXPECT_TRUE(T.matrix().isApprox(Eigen::Matrix4d::Identity()));
}

TEST(Geometry, ExpLogRoundTrip) {
  Rng rng(7);
  for (int k = 0; k < 200; ++k) {
    Twist t;
    for (int i = 0; i < 6; ++i) t[i] = rng.uniform(-1.5, 1.5);
    const Twist back = logSE3(expSE3(t));
    EXPECT_LT((back - t).norm(), 1e-9) << "sample " << k;
  }
}

TEST(Geometry, ExpOfPureTranslationAndPureRotation) {
  Twist t = Twist::Zero();
  t << 0.1, -0.2, 0.3, 0, 0, 0;
  EXPECT_TRUE(expSE3(t).translation().isApprox(Eigen::Vector3d(0.1, -0.2, 0.3)));
  t << 0, 0, 0, 0, 0, M_PI / 2;
  const Pose R = expSE3(t);
  EXPECT_TRUE((R.rotation() * Eigen::Vector3d::UnitX()).isApprox(Eigen::Vector3d::UnitY(), 1e-12));
}

TEST(Geometry, ExpMatchesMatrixExponentialSeries) {
  // exp of the 4x4 twist matrix by a long Taylor series is an independent reference.
  Twist t;
  t << 0.3, -0.1, 0.2, 0.4, -0.7, 0.25;
  Eigen::Matrix4d X = Eigen::Matrix4d::Zero();
  X.block<3, 3>(0, 0) = skew(t.tail<3>());
  X.block<3, 1>(0, 3) = t.head<3>();
  Eigen::Matrix4d sum = Eigen::Matrix4d::Identity(), term = Eigen::Matrix4d::Identity();
  for (int k = 1; k < 40; ++k) {
    term = term * X / k;
    sum += term;
  }
  EXPECT_LT((expSE3(t).matrix() - sum).norm(), 1e-12);
}

TEST(Geometry, BodyFrameIntegrationComposesOnTheRight) {
  Pose wMc = Pose::Identity();
  wMc.linear() = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  Twist v = Twist::Zero();
  v[0] = 1.0;  // forward along camera x for 0.5 s
  const Pose moved = integrateBodyTwist(wMc, v, 0.5);
  // Camera x points along world y after the 90 degree yaw.
  EXPECT_TRUE(moved.translation().isApprox(Eigen::Vector3d(0, 0.5, 0), 1e-12));
}

TEST(Geometry, Errors) {
  Pose a = Pose::Identity(), b = Pose::Identity();
  b.translation() << 0.03, 0.04, 0;
  EXPECT_NEAR(translationErrorCm(a, b), 5.0, 1e-12);
  b.linear() = Eigen::AngleAxisd(30.0 * M_PI / 180.0, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  EXPECT_NEAR(rotationErrorDeg(a, b), 30.0, 1e-9);
  EXPECT_NEAR(rotationErrorDeg(b, a), 30.0, 1e-9);
  const Pose r = rollAboutOpticalAxis(a, M_PI);
  EXPECT_NEAR(rotationErrorDeg(a, r), 180.0, 1e-9);
}
