// The initial pose sampler against the reference generator's test vectors (SIMULATION.md "Initial poses").
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>

#include "artvs/core/error.h"
#include "artvs/core/geometry.h"
#include "artvs/simulation/poses.h"
#include "artvs/simulation/scene.h"

using namespace artvs;

namespace {

constexpr double kVectorTol = 1e-6;  // the vectors are printed with 6 decimals

struct Summary {
  double mean, std, min, max;
};

Summary summarise(const std::vector<double>& v) {
  const double mean = std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
  double ss = 0;
  for (double x : v) ss += (x - mean) * (x - mean);
  return {mean, std::sqrt(ss / static_cast<double>(v.size())), *std::min_element(v.begin(), v.end()),
          *std::max_element(v.begin(), v.end())};
}

}  // namespace

TEST(InitialPoses, PositionsAndLookAtPointsMatchReferenceVectors) {
  const auto poses = sampleInitialPoses();
  ASSERT_EQ(poses.size(), 500u);
  EXPECT_LT((poses[0].wMc.translation() - Eigen::Vector3d(-0.298892, -0.544685, 0.663045)).norm(), kVectorTol)
      << poses[0].wMc.translation().transpose();
  EXPECT_LT((poses[1].wMc.translation() - Eigen::Vector3d(-0.547837, -0.460292, 0.641160)).norm(), kVectorTol);
  EXPECT_LT((poses[0].look_at - Eigen::Vector3d(0.043737, -0.066986, 0.01)).norm(), kVectorTol);
  EXPECT_LT((poses[125].look_at - Eigen::Vector3d(0.140154, 0.077180, 0.01)).norm(), kVectorTol);
  // Look-at radii follow the circle index: 0.08 (c + 1) for samples c * 125 .. c * 125 + 124.
  for (int c = 0; c < 4; ++c)
    EXPECT_NEAR(poses[static_cast<size_t>(c * 125 + 7)].look_at.head<2>().norm(), 0.08 * (c + 1), 1e-12);
}

TEST(InitialPoses, FirstLinkRotationMatchesReferenceVector) {
  const auto poses = sampleInitialPoses();
  Eigen::Matrix3d expected;
  expected << 0.389941, -0.797471, -0.460420,  //
      0.543663, -0.204179, 0.814090,           //
      -0.743221, -0.567760, 0.353937;
  const Eigen::Matrix3d link = linkFromOptical(poses[0].wMc.linear());
  EXPECT_LT((link - expected).cwiseAbs().maxCoeff(), kVectorTol) << link;
  // The optical axis (z) is the link's forward axis and points at the look-at point.
  const Eigen::Vector3d to_focus = (poses[0].look_at - poses[0].wMc.translation()).normalized();
  EXPECT_LT((poses[0].wMc.linear().col(2) - to_focus).norm(), 1e-12);
}

TEST(InitialPoses, LinkOpticalConversionAgreesWithDesiredPose) {
  Eigen::Matrix3d desired_link;
  desired_link << 0, 0, 1, 0, 1, 0, -1, 0, 0;
  EXPECT_LT((opticalFromLink(desired_link) - desiredCameraPose().linear()).norm(), 1e-15);
  EXPECT_LT((linkFromOptical(opticalFromLink(desired_link)) - desired_link).norm(), 1e-15);
}

TEST(InitialPoses, InitialErrorStatisticsMatchReference) {
  const auto poses = sampleInitialPoses();
  std::vector<double> et, er;
  for (const auto& p : poses) {
    et.push_back(translationErrorCm(p.wMc, desiredCameraPose()));
    er.push_back(rotationErrorDeg(p.wMc, desiredCameraPose()));
  }
  const Summary t = summarise(et), r = summarise(er);
  // SIMULATION.md: 46.42 +- 16.99 cm (3.34 .. 84.23), 74.12 +- 27.71 deg (9.84 .. 137.35), rounded to 0.01.
  EXPECT_NEAR(t.mean, 46.42, 0.006);
  EXPECT_NEAR(t.std, 16.99, 0.006);
  EXPECT_NEAR(t.min, 3.34, 0.006);
  EXPECT_NEAR(t.max, 84.23, 0.006);
  EXPECT_NEAR(r.mean, 74.12, 0.006);
  EXPECT_NEAR(r.std, 27.71, 0.006);
  EXPECT_NEAR(r.min, 9.84, 0.006);
  EXPECT_NEAR(r.max, 137.35, 0.006);
}

TEST(InitialPoses, RollIsDeterministicLinspace) {
  // Samples i and i + 125 share the roll; the first of a circle is rolled by -120 deg, the last by +120 deg.
  const auto poses = sampleInitialPoses();
  auto roll_of = [&](size_t i) {
    // Undo the look-at part: the roll about link x is the angle between the rolled and unrolled link frames.
    const Eigen::Matrix3d link = linkFromOptical(poses[i].wMc.linear());
    const Eigen::Vector3d fwd = link.col(0);
    const Eigen::Vector3d right = (-fwd.cross(Eigen::Vector3d(-1, 0, 0))).normalized();
    const Eigen::Vector3d up = right.cross(fwd);
    return std::atan2(link.col(2).dot(right), link.col(2).dot(up)) * 180.0 / M_PI;
  };
  EXPECT_NEAR(std::abs(roll_of(0)), 120.0, 1e-9);
  EXPECT_NEAR(std::abs(roll_of(124)), 120.0, 1e-9);
  EXPECT_NEAR(roll_of(62), 0.0, 1e-9);  // linspace(-120, 120, 125)[62] = 0
}

TEST(InitialPoses, SmallerSetIsDifferentAndBadCountIsAnError) {
  PoseSamplerParams params;
  params.count = 8;
  const auto small = sampleInitialPoses(params);
  ASSERT_EQ(small.size(), 8u);
  // Positions are drawn first, so the first positions coincide; the look-at points (drawn after all
  // positions) do not.
  const auto full = sampleInitialPoses();
  EXPECT_EQ(small[0].wMc.translation(), full[0].wMc.translation());
  EXPECT_GT((small[0].look_at - full[0].look_at).norm(), 1e-6);
  params.count = 10;
  EXPECT_THROW(sampleInitialPoses(params), Error);
  params.count = 0;
  EXPECT_THROW(sampleInitialPoses(params), Error);
}
