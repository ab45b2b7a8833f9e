#include <cmath>
#include <cstdio>
#include <limits>

#include <gtest/gtest.h>

#include "artvs/core/error.h"
#include "artvs/core/geometry.h"
#include "artvs/core/random.h"
#include "artvs/servoing/ibvs.h"

#ifdef ARTVS_HAVE_VISP
#include <visp3/core/vpRobust.h>
#include <visp3/visual_features/vpFeaturePoint.h>
#include <visp3/vs/vpServo.h>
#endif

using namespace artvs;

namespace {

CameraIntrinsics testCamera() { return {1130.1787, 1130.1787, 720, 540, 1440, 1080}; }

struct Scenario {
  Correspondences matches;
  cv::Mat depth;
};

// Random correspondences with a smooth random depth map.
Scenario randomScenario(uint64_t seed, int k) {
  Rng rng(seed);
  Scenario s;
  s.depth = cv::Mat(1080, 1440, CV_32F);
  const double a = rng.uniform(-1e-4, 1e-4), b = rng.uniform(-1e-4, 1e-4), c = rng.uniform(0.3, 0.9);
  for (int v = 0; v < s.depth.rows; ++v)
    for (int u = 0; u < s.depth.cols; ++u) s.depth.at<float>(v, u) = static_cast<float>(c + a * u + b * v);
  for (int i = 0; i < k; ++i) {
    Correspondence m;
    m.current = {rng.uniform(10, 1430), rng.uniform(10, 1070)};
    m.desired = m.current + Eigen::Vector2d(rng.uniform(-80, 80), rng.uniform(-80, 80));
    s.matches.push_back(m);
  }
  return s;
}

}  // namespace

TEST(Ibvs, InteractionMatrixRowsFollowTheTextbook) {
  Eigen::VectorXd x(1), y(1), Z(1);
  x << 0.2;
  y << -0.1;
  Z << 0.5;
  const Eigen::MatrixXd L = interactionMatrix(x, y, Z);
  Eigen::Matrix<double, 2, 6> expected;
  expected << -2, 0, 0.4, -0.02, -1.04, -0.1, 0, -2, -0.2, 1.01, 0.02, -0.2;
  EXPECT_LT((L - expected).norm(), 1e-12);
}

TEST(Ibvs, PseudoInverseOfFullRankMatrixIsLeftInverse) {
  Rng rng(1);
  Eigen::MatrixXd A(12, 6);
  for (int i = 0; i < A.size(); ++i) A.data()[i] = rng.normal();
  const Eigen::MatrixXd P = pseudoInverse(A, 1e-6);
  EXPECT_LT((P * A - Eigen::MatrixXd::Identity(6, 6)).norm(), 1e-10);
}

TEST(Ibvs, ZeroErrorGivesZeroVelocity) {
  auto s = randomScenario(3, 24);
  for (auto& m : s.matches) m.desired = m.current;
  IbvsController ctrl(testCamera());
  const auto out = ctrl.update(s.matches, s.depth);
  ASSERT_TRUE(out.valid);
  EXPECT_LT(out.raw.norm(), 1e-12);
}

TEST(Ibvs, MatchesVispServoEyeInHandCurrent) {
#ifndef ARTVS_HAVE_VISP
  GTEST_SKIP() << "ViSP not available: reference comparison skipped";
#else
  const CameraIntrinsics cam = testCamera();
  for (uint64_t seed = 0; seed < 20; ++seed) {
    auto s = randomScenario(seed, 24);
    IbvsParams p;
    p.gain = 0.2;
    IbvsController ctrl(cam, p);
    const auto ours = ctrl.update(s.matches, s.depth);
    ASSERT_TRUE(ours.valid);

    vpServo task;
    task.setServo(vpServo::EYEINHAND_CAMERA);
    task.setInteractionMatrixType(vpServo::CURRENT, vpServo::PSEUDO_INVERSE);
    task.setLambda(p.gain);
    task.setPseudoInverseThreshold(p.pinv_tolerance);
    std::vector<vpFeaturePoint> cur(s.matches.size()), des(s.matches.size());
    for (size_t i = 0; i < s.matches.size(); ++i) {
      const auto& m = s.matches[i];
      const Eigen::Vector2d xc = cam.normalise(m.current), xd = cam.normalise(m.desired);
      const double Z =
          s.depth.at<float>(static_cast<int>(std::lround(m.current.y())), static_cast<int>(std::lround(m.current.x())));
      cur[i].buildFrom(xc.x(), xc.y(), Z);
      des[i].buildFrom(xd.x(), xd.y(), Z);
      task.addFeature(cur[i], des[i]);
    }
    const vpColVector v = task.computeControlLaw();
    ASSERT_EQ(v.size(), 6u);
    Twist ref;
    for (unsigned i = 0; i < 6; ++i) ref[i] = v[i];
    // First call of a run: the command is the raw law (no smoothing history), as long as it is inside the clip.
    EXPECT_LT((ours.raw - ref).norm() / ref.norm(), 1e-9) << "seed " << seed;
  }
#endif
}

// The task's conditioning against vpServo on the same points: rank and smallest singular value of L, for general
// layouts (rank 6) and for degenerate ones: 3 distinct points repeated (rank 6 needs 3 non-collinear points, so
// still 6), and points all on one line through the centre at one depth (rank below 6).
TEST(Ibvs, RankAndSmallestSingularValueMatchVispServo) {
#ifndef ARTVS_HAVE_VISP
  GTEST_SKIP() << "ViSP not available: reference comparison skipped";
#else
  const CameraIntrinsics cam = testCamera();
  std::vector<Scenario> cases;
  for (uint64_t seed = 0; seed < 10; ++seed) cases.push_back(randomScenario(seed, 24));
  Scenario line = randomScenario(50, 8);
  line.depth.setTo(0.5f);
  for (size_t i = 0; i < line.matches.size(); ++i) {  // on the image row through the principal point
    line.matches[i].current = {100.0 + 150.0 * static_cast<double>(i), 540.0};
    line.matches[i].desired = line.matches[i].current + Eigen::Vector2d(5, 3);
  }
  cases.push_back(line);
  int degenerate = 0;
  for (const Scenario& s : cases) {
    IbvsController ctrl(cam);
    const IbvsOutput ours = ctrl.update(s.matches, s.depth);
    ASSERT_TRUE(ours.valid);
    vpServo task;
    task.setServo(vpServo::EYEINHAND_CAMERA);
    task.setInteractionMatrixType(vpServo::CURRENT, vpServo::PSEUDO_INVERSE);
    task.setLambda(0.2);
    task.setPseudoInverseThreshold(ctrl.params().pinv_tolerance);
    const PointFeatures f = ctrl.features(s.matches, s.depth);
    std::vector<vpFeaturePoint> cur(static_cast<size_t>(f.size())), des(cur.size());
    for (int i = 0; i < f.size(); ++i) {
      cur[static_cast<size_t>(i)].buildFrom(f.x[i], f.y[i], f.Z[i]);
      des[static_cast<size_t>(i)].buildFrom(f.xd[i], f.yd[i], f.Z[i]);
      task.addFeature(cur[static_cast<size_t>(i)], des[static_cast<size_t>(i)]);
    }
    task.computeControlLaw();
    const vpColVector sv = task.getTaskSingularValues();
    double smallest = sv[0];
    for (unsigned i = 0; i < sv.size(); ++i) smallest = std::min(smallest, sv[i]);
    EXPECT_EQ(ours.rank, static_cast<int>(task.getTaskRank()));
    EXPECT_NEAR(ours.smallest_singular_value, smallest, 1e-9 * std::max(1.0, sv[0]));
    if (ours.rank < 6) ++degenerate;
  }
  EXPECT_EQ(degenerate, 1) << "the collinear layout must lose rank, the random ones must not";
#endif
}

TEST(Ibvs, EmaWeightsTheNewValueAndResets) {
  auto s1 = randomScenario(5, 24), s2 = randomScenario(6, 24);
  IbvsParams p;
  p.clip = 1e9;
  IbvsController ctrl(testCamera(), p);
  const auto a = ctrl.update(s1.matches, s1.depth);
  EXPECT_TRUE(a.command.isApprox(a.raw));
  const auto b = ctrl.update(s2.matches, s2.depth);
  EXPECT_TRUE(b.command.isApprox(0.8 * b.raw + 0.2 * a.command));
  ctrl.reset();
  const auto c = ctrl.update(s2.matches, s2.depth);
  EXPECT_TRUE(c.command.isApprox(c.raw));
}

TEST(Ibvs, CommandIsClippedPerComponent) {
  auto s = randomScenario(8, 24);
  for (auto& m : s.matches) m.desired = m.current + Eigen::Vector2d(900, 0);
  IbvsParams p;
  p.gain = 50;
  IbvsController ctrl(testCamera(), p);
  const auto out = ctrl.update(s.matches, s.depth);
  ASSERT_TRUE(out.valid);
  EXPECT_GT(out.raw.cwiseAbs().maxCoeff(), 1.0);
  EXPECT_LE(out.command.cwiseAbs().maxCoeff(), 1.0);
}

TEST(Ibvs, InvalidDepthDropsPointsAndSkipsBelowFour) {
  auto s = randomScenario(9, 6);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  s.depth.setTo(nan);
  IbvsController ctrl(testCamera());
  auto out = ctrl.update(s.matches, s.depth);
  EXPECT_FALSE(out.valid);
  EXPECT_EQ(out.dropped_depth, 6);
  EXPECT_TRUE(out.command.isZero());
  EXPECT_FALSE(out.reason.empty());

  // Four good points are enough; zeros and out-of-image points are dropped.
  auto t = randomScenario(10, 6);
  const auto& m0 = t.matches[0];
  t.depth.at<float>(static_cast<int>(std::lround(m0.current.y())), static_cast<int>(std::lround(m0.current.x()))) =
      0.0f;
  t.matches[1].current = {-50, 20};
  out = ctrl.update(t.matches, t.depth);
  EXPECT_TRUE(out.valid);
  EXPECT_EQ(out.used, 4);
  EXPECT_EQ(out.dropped_depth, 2);
}

TEST(Ibvs, EmptyInputsGiveZeroCommandNotACrash) {
  IbvsController ctrl(testCamera());
  EXPECT_FALSE(ctrl.update({}, cv::Mat()).valid);
  EXPECT_FALSE(ctrl.update({}, cv::Mat::zeros(10, 10, CV_32F)).valid);
  EXPECT_FALSE(ctrl.update(randomScenario(1, 24).matches, cv::Mat::zeros(10, 10, CV_8U)).valid);
}

TEST(Ibvs, ClosedLoopOnExactPointsConverges) {
  // Four 3D points seen from a displaced camera: iterating the law with exact projections drives the error to zero.
  const CameraIntrinsics cam = testCamera();
  std::vector<Eigen::Vector3d> world = {{-0.1, -0.1, 0}, {0.1, -0.1, 0}, {0.1, 0.1, 0}, {-0.1, 0.12, 0}};
  Pose desired = Pose::Identity();
  desired.translation() << 0, 0, -0.5;
  Pose current = desired;
  current.translation() += Eigen::Vector3d(0.05, -0.03, -0.1);
  current.linear() = Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  IbvsParams p;
  p.ema_alpha = 1.0;
  p.gain = 0.5;
  IbvsController ctrl(cam, p);
  for (int it = 0; it < 200; ++it) {
    Correspondences cs;
    cv::Mat depth(cam.height, cam.width, CV_32F, cv::Scalar(0));
    for (const auto& X : world) {
      const Eigen::Vector3d pc = current.inverse() * X, pd = desired.inverse() * X;
      Correspondence m;
      m.current = cam.project(pc);
      m.desired = cam.project(pd);
      depth.at<float>(static_cast<int>(std::lround(m.current.y())), static_cast<int>(std::lround(m.current.x()))) =
          static_cast<float>(pc.z());
      cs.push_back(m);
    }
    const auto out = ctrl.update(cs, depth);
    ASSERT_TRUE(out.valid);
    current = integrateBodyTwist(current, out.command, 0.5);
  }
  EXPECT_LT((current.translation() - desired.translation()).norm(), 2e-3);
}

// The robust law's weights against ViSP's own M-estimator (vpRobust, Tukey), outliers included, both medians (odd
// and even counts) and the scale floor.
TEST(Ibvs, TukeyWeightsMatchVispRobust) {
#ifndef ARTVS_HAVE_VISP
  GTEST_SKIP() << "ViSP not available: reference comparison skipped";
#else
  for (uint64_t seed = 0; seed < 12; ++seed) {
    Rng rng(seed);
    const int n = 20 + static_cast<int>(seed % 2);  // even and odd counts
    std::vector<double> r(static_cast<size_t>(n));
    for (double& v : r) v = std::abs(rng.normal()) * 2.0 + 1.0;
    for (int i = 0; i < 3; ++i) r[static_cast<size_t>(i) * 5] += 40.0 * (i + 1);  // gross outliers
    const double floor = seed < 6 ? 0.5 : 5.0;  // the second half: the floor is the scale
    const std::vector<double> ours = tukeyWeights(r, floor);
    vpColVector residues(static_cast<unsigned>(n)), weights(static_cast<unsigned>(n));
    for (int i = 0; i < n; ++i) residues[static_cast<unsigned>(i)] = r[static_cast<size_t>(i)];
    vpRobust robust;
    robust.setMinMedianAbsoluteDeviation(floor);
    robust.MEstimator(vpRobust::TUKEY, residues, weights);
    for (int i = 0; i < n; ++i)
      EXPECT_NEAR(ours[static_cast<size_t>(i)], weights[static_cast<unsigned>(i)], 1e-9) << "seed " << seed << " " << i;
    EXPECT_EQ(ours[0], 0.0) << "a gross outlier keeps no weight";
  }
#endif
  EXPECT_TRUE(tukeyWeights({}, 1.0).empty());
}

// A few wrong correspondences among consistent ones: the robust law gives them no weight, so its command is the
// command of the consistent ones alone; the plain law is pulled away by them.
TEST(Ibvs, RobustLawIgnoresAFewWrongCorrespondences) {
  auto s = randomScenario(5, 24);
  for (auto& m : s.matches) m.desired = m.current + Eigen::Vector2d(2.0, -1.0);  // one coherent small error
  Correspondences with_outliers = s.matches, inliers;
  for (int i = 0; i < 3; ++i) with_outliers[static_cast<size_t>(i) * 7].desired += Eigen::Vector2d(60.0, 35.0 * i);
  for (size_t i = 0; i < s.matches.size(); ++i)
    if (i % 7 != 0 || i > 14) inliers.push_back(s.matches[i]);
  ASSERT_EQ(inliers.size(), 21u);
  IbvsParams plain, robust;
  robust.robust = true;
  const IbvsOutput clean = IbvsController(testCamera(), plain).update(inliers, s.depth);
  const IbvsOutput pulled = IbvsController(testCamera(), plain).update(with_outliers, s.depth);
  const IbvsOutput kept = IbvsController(testCamera(), robust).update(with_outliers, s.depth);
  ASSERT_TRUE(clean.valid && pulled.valid && kept.valid);
  EXPECT_LT((kept.raw - clean.raw).norm(), 1e-9 * clean.raw.norm());
  EXPECT_EQ(kept.outliers, 3);
  EXPECT_EQ(pulled.outliers, 0);
  EXPECT_GT((pulled.raw - clean.raw).norm(), 0.5 * clean.raw.norm());
  // Without outliers (equal error norms: every weight 1) the robust law is the plain one.
  const IbvsOutput same = IbvsController(testCamera(), robust).update(inliers, s.depth);
  EXPECT_EQ(same.outliers, 0);
  EXPECT_LT((same.raw - clean.raw).norm(), 1e-9 * clean.raw.norm());
}

// Far from the goal the right points' errors differ a lot (a roll moves the image's edges, not its centre), so
// weights of the error norms take some right points for outliers and the command leans towards the centre's; the
// model residual keeps every point that agrees with the one camera motion and drops only the wrong ones.
TEST(Ibvs, ModelResidualWeightsKeepTheRightPointsOfALargeRollAndDropTheWrongOnes) {
  const CameraIntrinsics cam = testCamera();
  const cv::Mat depth(1080, 1440, CV_32F, cv::Scalar(0.6f));  // a fronto-parallel plane: the roll is exact in L
  Rng rng(11);
  Correspondences right;
  const double roll = 25.0 * M_PI / 180.0;
  for (int i = 0; i < 24; ++i) {
    Correspondence m;
    m.current = {rng.uniform(20, 1420), rng.uniform(20, 1060)};
    const Eigen::Vector2d c(m.current.x() - cam.cx, m.current.y() - cam.cy);
    m.desired = Eigen::Vector2d(cam.cx, cam.cy) + Eigen::Rotation2Dd(roll) * c;
    right.push_back(m);
  }
  Correspondences with_wrong = right;
  for (int i = 0; i < 3; ++i) with_wrong[static_cast<size_t>(i) * 8].desired += Eigen::Vector2d(-150.0, 90.0 + 40 * i);
  IbvsParams plain, by_error, by_model;
  by_error.robust = by_model.robust = true;
  by_model.robust_residual = RobustResidual::Model;
  const IbvsOutput clean = IbvsController(cam, plain).update(right, depth);
  const IbvsOutput model = IbvsController(cam, by_model).update(with_wrong, depth);
  const IbvsOutput error = IbvsController(cam, by_error).update(with_wrong, depth);
  ASSERT_TRUE(clean.valid && model.valid && error.valid);
  EXPECT_EQ(model.outliers, 3);
  EXPECT_LT((model.raw - clean.raw).norm(), 1e-6 * clean.raw.norm());
  EXPECT_GT((error.raw - clean.raw).norm(), 0.05 * clean.raw.norm());
  std::printf("[ model residual ] off the right points' twist: model %.1e, error norms %.3f (relative)\n",
              (model.raw - clean.raw).norm() / clean.raw.norm(), (error.raw - clean.raw).norm() / clean.raw.norm());
  // Only right points: the model residual is zero for each, so the law is the plain one.
  const IbvsOutput all_right = IbvsController(cam, by_model).update(right, depth);
  EXPECT_EQ(all_right.outliers, 0);
  EXPECT_LT((all_right.raw - clean.raw).norm(), 1e-9 * clean.raw.norm());
  // Fewer points than robust_model_min_points: too few for a consensus, the error norms decide.
  const Correspondences few(with_wrong.begin(), with_wrong.begin() + 12);
  const IbvsOutput few_model = IbvsController(cam, by_model).update(few, depth);
  const IbvsOutput few_error = IbvsController(cam, by_error).update(few, depth);
  EXPECT_EQ(few_model.raw, few_error.raw);
  EXPECT_STREQ(robustResidualName(robustResidualFromName("model")), "model");
  EXPECT_THROW(robustResidualFromName("huber"), Error);
}
