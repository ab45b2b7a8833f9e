#include <cmath>

#include <gtest/gtest.h>
#include <Eigen/Geometry>

#include "artvs/core/random.h"
#include "artvs/live/twist_frame.h"
#include "live/twist_literal.h"

#ifdef ARTVS_HAVE_VISP
#include <visp3/core/vpHomogeneousMatrix.h>
#include <visp3/core/vpVelocityTwistMatrix.h>
#endif

using namespace artvs;

namespace {

using artvs::testing::twist;

// c in b: rotated 90 degrees about z (x_c -> y_b, y_c -> -x_b), origin at p = (1, 0, 0).
Pose quarterTurnAtX() {
  Pose bMc = Pose::Identity();
  bMc.linear() = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  bMc.translation() = Eigen::Vector3d(1, 0, 0);
  return bMc;
}

}  // namespace

TEST(TwistFrame, RotationAboutTheCameraAxisMovesTheBaseOrigin) {
  // Spinning about the camera's z axis (through p, parallel to b's z): b's origin sits at -x from the axis, so the
  // body point there moves with w x r = (0, 0, 1) x (-1, 0, 0) = (0, -1, 0).
  const Twist out = twistInFrame(twist(0, 0, 0, 0, 0, 1), quarterTurnAtX());
  EXPECT_LT((out - twist(0, -1, 0, 0, 0, 1)).norm(), 1e-12) << out.transpose();
}

TEST(TwistFrame, RotationAboutCameraXBecomesBaseY) {
  // w_c = x_c = y_b; r = (-1, 0, 0) from the axis: (0, 1, 0) x (-1, 0, 0) = (0, 0, 1).
  const Twist out = twistInFrame(twist(0, 0, 0, 1, 0, 0), quarterTurnAtX());
  EXPECT_LT((out - twist(0, 0, 1, 0, 1, 0)).norm(), 1e-12) << out.transpose();
}

TEST(TwistFrame, TranslationIsRotatedIntoTheBaseAxes) {
  // R (1, 2, 3) = (-2, 1, 3); with w_c = (0, 0, 1) the base origin adds (0, -1, 0).
  const Twist out = twistInFrame(twist(1, 2, 3, 0, 0, 1), quarterTurnAtX());
  EXPECT_LT((out - twist(-2, 0, 3, 0, 0, 1)).norm(), 1e-12) << out.transpose();
}

TEST(TwistFrame, TwistAtTheCameraOriginIsTheRotatedCameraTwist) {
  const Pose bMc = quarterTurnAtX();
  const Twist out = twistAtPoint(twist(1, 2, 3, 0.5, -0.25, 1), bMc, bMc.translation());
  EXPECT_LT((out - twist(-2, 1, 3, 0.25, 0.5, 1)).norm(), 1e-12) << out.transpose();
}

TEST(TwistFrame, TwistAtAToolPointAddsTheLeverArm) {
  // Tool point 0.2 m along the camera's optical axis: p + R (0, 0, 0.2) = (1, 0, 0.2). w_b = (0, 1, 0) (w_c = x_c):
  // v = w_b x (0, 0, 0.2) = (0.2, 0, 0).
  const Pose bMc = quarterTurnAtX();
  const Twist out = twistAtPoint(twist(0, 0, 0, 1, 0, 0), bMc, Eigen::Vector3d(1, 0, 0.2));
  EXPECT_LT((out - twist(0.2, 0, 0, 0, 1, 0)).norm(), 1e-12) << out.transpose();
}

TEST(TwistFrame, MatchesVispVelocityTwistMatrix) {
#ifndef ARTVS_HAVE_VISP
  GTEST_SKIP() << "ViSP not available: reference comparison skipped";
#else
  // bVc = [R, [t]x R; 0, R] maps a twist at c's origin in c to one at b's origin in b.
  Rng rng(11);
  for (int trial = 0; trial < 50; ++trial) {
    const Eigen::Vector3d axis = Eigen::Vector3d(rng.normal(), rng.normal(), rng.normal()).normalized();
    Pose bMc = Pose::Identity();
    bMc.linear() = Eigen::AngleAxisd(rng.uniform(-M_PI, M_PI), axis).toRotationMatrix();
    bMc.translation() = Eigen::Vector3d(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
    Twist v;
    for (int i = 0; i < 6; ++i) v[i] = rng.uniform(-1, 1);
    vpHomogeneousMatrix M;
    for (unsigned r = 0; r < 4; ++r)
      for (unsigned c = 0; c < 4; ++c) M[r][c] = bMc.matrix()(r, c);
    vpColVector vc(6);
    for (unsigned i = 0; i < 6; ++i) vc[i] = v[static_cast<int>(i)];
    const vpColVector ref = vpVelocityTwistMatrix(M) * vc;
    const Twist got = twistInFrame(v, bMc);
    for (int i = 0; i < 6; ++i) EXPECT_NEAR(got[i], ref[static_cast<unsigned>(i)], 1e-12) << "trial " << trial;
  }
#endif
}
