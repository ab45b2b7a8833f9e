#include <limits>

#include <gtest/gtest.h>

#include <cmath>

#include "artvs/core/error.h"
#include "artvs/core/geometry.h"
#include "artvs/simulation/oracle_method.h"
#include "artvs/simulation/poses.h"
#include "artvs/simulation/trial.h"
#include "simulation/poster_world.h"

using namespace artvs;

namespace {

using World = artvs::testing::PosterWorld;
const World& world() { return artvs::testing::posterWorld(); }

// Test doubles for the ending rules.
class SilentMethod final : public ServoMethod {
 public:
  std::string name() const override { return "silent"; }
  void setDesired(const Frame&, uint64_t) override {}
  MethodStep match(const Frame&) override { return {}; }
};

// The oracle with current and desired swapped: the law then drives the camera away from the goal.
class BackwardsOracle final : public ServoMethod {
 public:
  explicit BackwardsOracle(const World& w) : oracle_(w.scene, w.camera) {}
  std::string name() const override { return "backwards"; }
  void setDesired(const Frame& d, uint64_t seed) override { oracle_.setDesired(d, seed); }
  MethodStep match(const Frame& f) override {
    MethodStep s = oracle_.match(f);
    for (auto& m : s.matches) std::swap(m.current, m.desired);
    return s;
  }

 private:
  OracleMethod oracle_;
};

}  // namespace

TEST(Trial, JudgingRule) {
  EXPECT_TRUE(judgeConverged(0.5, 0.5, 40, 60));   // absolute
  EXPECT_TRUE(judgeConverged(3.0, 5.0, 40, 60));   // relative (7.5%, 8.3%)
  EXPECT_FALSE(judgeConverged(3.0, 7.0, 40, 60));  // rotation only 11.7% reduced
  EXPECT_FALSE(judgeConverged(1.2, 0.5, 10, 60));  // 12% and above 1 cm
  EXPECT_TRUE(judgeConverged(0.9, 0.9, 5, 5));
}

TEST(Trial, ClockParsing) {
  EXPECT_EQ(SimClock::parse("fixed").step(123.0), 1.0 / 15.0);
  EXPECT_EQ(SimClock::parse("wall").step(0.25), 0.25);
  EXPECT_DOUBLE_EQ(SimClock::parse("fps:2.9").step(0.0), 1.0 / 2.9);
  EXPECT_EQ(SimClock::parse("fps:2.9").toString(), "fps:2.9");
  EXPECT_THROW(SimClock::parse("fps:"), Error);
  EXPECT_THROW(SimClock::parse("fps:-3"), Error);
  EXPECT_THROW(SimClock::parse("fps:3x"), Error);
  EXPECT_THROW(SimClock::parse("realtime"), Error);
}

TEST(Trial, NoCorrespondencesAbortAfterTenIterationsWithZeroCommand) {
  const auto& w = world();
  const auto poses = sampleInitialPoses();
  SilentMethod m;
  TrialConfig cfg;
  cfg.record_trace = true;
  const TrialResult r = runTrial(m, w.desired(), w.desired_wMc, w.renderer, poses[0].wMc, 1, cfg);
  EXPECT_EQ(r.stop_reason, "no_matches");
  EXPECT_EQ(r.iterations, 10);
  EXPECT_FALSE(r.converged);
  EXPECT_EQ(r.skipped_iterations, 10);
  for (const auto& t : r.trace) EXPECT_TRUE(t.command.isZero());
  EXPECT_NEAR(r.et_cm, r.et0_cm, 1e-9);  // the camera never moved
}

TEST(Trial, WrongCorrespondencesDiverge) {
  const auto& w = world();
  const auto poses = sampleInitialPoses();
  BackwardsOracle m(w);
  TrialConfig cfg;
  cfg.rotation_alignment = false;
  const TrialResult r = runTrial(m, w.desired(), w.desired_wMc, w.renderer, poses[1].wMc, 1, cfg);
  EXPECT_FALSE(r.converged);
  EXPECT_TRUE(r.stop_reason == "diverged" || r.stop_reason == "no_matches") << r.stop_reason;
}

TEST(OracleSlow, ConvergesOnTheFirst20Of500PosesBelowOneMillimetre) {
  const auto& w = world();
  const auto poses = sampleInitialPoses();
  const Frame desired = w.desired();
  // The protocol's pixel early stop (mean error <= 0.5 px, about 0.1 cm here) would end the run right at the
  // threshold under test; without it the trial ends on the pose criterion (50 iterations below 0.1 cm / 0.1 deg).
  TrialConfig cfg;
  cfg.pixel_settled_iterations = cfg.max_iterations + 1;
  for (int i = 0; i < 20; ++i) {
    OracleMethod m(w.scene, w.camera);
    const TrialResult r = runTrial(m, desired, w.desired_wMc, w.renderer, poses[static_cast<size_t>(i)].wMc,
                                   static_cast<uint64_t>(i), cfg);
    EXPECT_TRUE(r.converged) << "pose " << i << ": " << r.stop_reason;
    EXPECT_LT(r.et_cm, 0.1) << "pose " << i;
    EXPECT_LT(r.er_deg, 0.1) << "pose " << i;
  }
}

TEST(Trial, RotationAlignmentRollsTheCameraByTheChosenAngle) {
  // Roll the desired pose by 180 degrees: the oracle must pick a = 180 and the alignment must undo the roll.
  const auto& w = world();
  const Pose start = rollAboutOpticalAxis(w.desired_wMc, M_PI);
  OracleMethod m(w.scene, w.camera);
  TrialConfig cfg;
  cfg.max_iterations = 1;
  const TrialResult r = runTrial(m, w.desired(), w.desired_wMc, w.renderer, start, 3, cfg);
  EXPECT_EQ(r.rotation_deg, 180);
  EXPECT_LT(r.er_deg, 1e-6);
  for (int a : {90, 270}) {
    OracleMethod m2(w.scene, w.camera);
    // Rolling the camera by -a rotates the image content by +a; the oracle must answer a to undo it.
    const Pose rolled = rollAboutOpticalAxis(w.desired_wMc, a * M_PI / 180.0);
    const TrialResult r2 = runTrial(m2, w.desired(), w.desired_wMc, w.renderer, rolled, 3, cfg);
    EXPECT_EQ(r2.rotation_deg, a) << a;
    EXPECT_LT(r2.er_deg, 1e-6);
  }
}

TEST(Trial, IdealRotationIsTheMultipleOf90ClosestToTheDesiredPose) {
  const Pose desired = world().desired_wMc;
  for (const int a : {0, 90, 180, 270})
    for (const double off : {-40.0, 0.0, 35.0}) {
      // Rolled by a + off and tilted 30 degrees about the camera x axis: the alignment should answer a.
      Pose start = rollAboutOpticalAxis(desired, (a + off) * M_PI / 180.0);
      start.linear() = start.linear() * Eigen::AngleAxisd(30 * M_PI / 180, Eigen::Vector3d::UnitX()).toRotationMatrix();
      EXPECT_EQ(idealRotationDeg(start, desired), a) << a << " + " << off;
    }
  // The trial records it beside the chosen angle.
  OracleMethod m(world().scene, world().camera);
  TrialConfig cfg;
  cfg.max_iterations = 1;
  const TrialResult r = runTrial(m, world().desired(), desired, world().renderer,
                                 rollAboutOpticalAxis(desired, 100 * M_PI / 180), 3, cfg);
  EXPECT_EQ(r.ideal_rotation_deg, 90);
  EXPECT_EQ(r.rotation_deg, 90);
  // And the roll left after it: rolled by 100, back by 90, 10 degrees remain (to undo by rolling -10).
  ASSERT_TRUE(r.alignment.has_value());
  EXPECT_NEAR(r.residual_roll_deg, -10, 1e-9);
  EXPECT_EQ(r.alignment->candidates.size(), 4u);
  EXPECT_TRUE(alignmentRight(r.residual_roll_deg, r.alignment->spacing));
}

TEST(Trial, ResidualRollIsTheTwistAboutTheOpticalAxis) {
  const Pose desired = world().desired_wMc;
  for (const double roll : {-170.0, -37.0, 0.0, 12.5, 90.0, 179.0}) {
    const Pose rolled = rollAboutOpticalAxis(desired, roll * M_PI / 180.0);
    EXPECT_NEAR(residualRollDeg(rolled, desired), -roll, 1e-9) << roll;
    // A tilt about the camera x axis (a swing) leaves the twist as it was.
    Pose tilted = rolled;
    tilted.linear() = tilted.linear() * Eigen::AngleAxisd(25 * M_PI / 180, Eigen::Vector3d::UnitX()).toRotationMatrix();
    EXPECT_NEAR(residualRollDeg(tilted, desired), -roll, 1e-9) << roll;
  }
  // Consistent with the quarter-turn ideal: the nearest multiple of 90 to -residual.
  for (int deg = -172; deg < 180; deg += 10) {
    const Pose rolled = rollAboutOpticalAxis(desired, deg * M_PI / 180.0);
    const int nearest = ((static_cast<int>(std::lround(deg / 90.0)) * 90) % 360 + 360) % 360;
    EXPECT_EQ(idealRotationDeg(rolled, desired), nearest) << deg;
  }
  EXPECT_TRUE(alignmentRight(15, 30));
  EXPECT_TRUE(alignmentRight(-15, 30));
  EXPECT_FALSE(alignmentRight(15.5, 30));
  EXPECT_FALSE(alignmentRight(-46, 90));
}

TEST(Trial, SameSeedSameTrial) {
  const auto& w = world();
  const auto poses = sampleInitialPoses();
  TrialConfig cfg;
  cfg.max_iterations = 40;
  OracleMethod a(w.scene, w.camera), b(w.scene, w.camera);
  const auto ra = runTrial(a, w.desired(), w.desired_wMc, w.renderer, poses[7].wMc, 11, cfg);
  const auto rb = runTrial(b, w.desired(), w.desired_wMc, w.renderer, poses[7].wMc, 11, cfg);
  EXPECT_EQ(ra.et_cm, rb.et_cm);
  EXPECT_EQ(ra.er_deg, rb.er_deg);
}

// The trace's ground-truth count: every oracle match is correct, the swapped ones are not, and a match is judged
// by its desired point and its current depth.
TEST(Trial, TraceCountsTheMatchesThatAgreeWithTheGroundTruth) {
  const auto& w = world();
  const auto poses = sampleInitialPoses();
  TrialConfig cfg;
  cfg.max_iterations = 5;
  cfg.record_trace = true;
  cfg.rotation_alignment = false;
  OracleMethod oracle(w.scene, w.camera);
  const TrialResult good = runTrial(oracle, w.desired(), w.desired_wMc, w.renderer, poses[2].wMc, 1, cfg);
  ASSERT_EQ(good.trace.size(), 5u);
  for (const auto& t : good.trace) {
    EXPECT_GT(t.matches, 0);
    EXPECT_EQ(t.correct, t.matches) << "iteration " << t.iteration;
  }
  BackwardsOracle backwards(w);
  const TrialResult bad = runTrial(backwards, w.desired(), w.desired_wMc, w.renderer, poses[2].wMc, 1, cfg);
  ASSERT_FALSE(bad.trace.empty());
  EXPECT_GT(bad.trace[0].matches, 0);
  EXPECT_EQ(bad.trace[0].correct, 0);

  // At the desired pose a match is correct iff its two points coincide (within 3 px) and it has a depth.
  const Frame d = w.desired();
  Correspondences m(3);
  m[0].current = m[0].desired = Eigen::Vector2d(700.3, 500.8);
  m[1].current = Eigen::Vector2d(700, 500), m[1].desired = Eigen::Vector2d(704, 500);
  m[2].current = m[2].desired = Eigen::Vector2d(300, 200);
  const auto correct = [&](const cv::Mat& depth) {
    return countCorrectMatches(pointFeatures(m, depth, w.camera, 1e-3, 50.0), m, w.desired_wMc, w.desired_wMc,
                               w.camera);
  };
  EXPECT_EQ(correct(d.depth), 2);
  cv::Mat no_depth = d.depth.clone();
  no_depth.at<float>(200, 300) = std::numeric_limits<float>::quiet_NaN();
  EXPECT_EQ(correct(no_depth), 1);
  EXPECT_EQ(correct(cv::Mat()), 0);
}
