#include <cmath>
#include <limits>
#include <string>

#include <gtest/gtest.h>

#include "artvs/core/error.h"
#include "artvs/core/random.h"
#include "artvs/live/twist_safety.h"
#include "live/twist_literal.h"

#ifdef ARTVS_HAVE_VISP
#include <visp3/robot/vpRobot.h>
#endif

using namespace artvs;

namespace {

using artvs::testing::twist;

TwistLimits limits(double ramp_in_s) {
  TwistLimits l;
  l.max_linear = 0.1;
  l.max_angular = 0.5;
  l.ramp_in_s = ramp_in_s;
  return l;
}

}  // namespace

TEST(TwistSafety, SaturationMatchesVispSaturateVelocities) {
#ifndef ARTVS_HAVE_VISP
  GTEST_SKIP() << "ViSP not available: reference comparison skipped";
#else
  Rng rng(7);
  vpColVector v_max(6);
  for (unsigned i = 0; i < 6; ++i) v_max[i] = i < 3 ? 0.1 : 0.5;
  int saturated = 0;
  for (int trial = 0; trial < 200; ++trial) {
    // Magnitudes from well inside to ten times over the limits, so both branches are exercised.
    const double spread = rng.uniform(0.01, 5.0);
    Twist v;
    vpColVector v_in(6);
    for (int i = 0; i < 6; ++i) {
      v[i] = rng.uniform(-spread, spread);
      v_in[static_cast<unsigned>(i)] = v[i];
    }
    const vpColVector ref = vpRobot::saturateVelocities(v_in, v_max);
    const Twist got = saturateTwist(v, 0.1, 0.5);
    for (int i = 0; i < 6; ++i) EXPECT_NEAR(got[i], ref[static_cast<unsigned>(i)], 1e-12) << "trial " << trial;
    if ((got - v).norm() > 0) ++saturated;
  }
  EXPECT_GT(saturated, 50);   // the random twists did exceed the limits
  EXPECT_LT(saturated, 200);  // and some did not
#endif
}

TEST(TwistSafety, TwistWithinLimitsIsUnchanged) {
  const Twist v = twist(0.1, -0.05, 0.02, 0.5, -0.3, 0.0);  // on the limit counts as within
  EXPECT_EQ(saturateTwist(v, 0.1, 0.5), v);
}

TEST(TwistSafety, SaturationKeepsTheDirectionAndBindsTheWorstComponent) {
  const Twist v = twist(0.4, -0.1, 0.05, 0.2, -1.0, 0.3);  // vx is 4x over, wy 2x: the factor is 1/4
  const Twist s = saturateTwist(v, 0.1, 0.5);
  EXPECT_LT((s - 0.25 * v).norm(), 1e-15);
  EXPECT_NEAR(s.normalized().dot(v.normalized()), 1.0, 1e-15);
  EXPECT_NEAR(std::abs(s[0]), 0.1, 1e-15);
}

TEST(CommandFilter, NonFiniteComponentGivesZeroAndSaysWhy) {
  CommandFilter filter(limits(0));
  for (const double bad : {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity(),
                           -std::numeric_limits<double>::infinity()}) {
    for (int i = 0; i < 6; ++i) {
      Twist v = twist(0.01, 0.02, 0.03, 0.04, 0.05, 0.06);
      v[i] = bad;
      std::string reason;
      const Twist out = filter.apply(v, 5.0, &reason);
      EXPECT_EQ(out, Twist::Zero()) << "component " << i;
      EXPECT_EQ(reason, "non_finite_command");
      EXPECT_EQ(filter.apply(v, 5.0), Twist::Zero());  // the reason pointer is optional
    }
  }
  // A finite command leaves the reason alone.
  std::string reason = "untouched";
  filter.apply(twist(0.01, 0, 0, 0, 0, 0), 5.0, &reason);
  EXPECT_EQ(reason, "untouched");
}

TEST(CommandFilter, RampsInLinearlyAfterARestart) {
  CommandFilter filter(limits(1.0));
  filter.restartRamp(10.0);
  const Twist v = twist(0.08, -0.04, 0.02, 0.4, -0.2, 0.1);  // within the limits: only the ramp scales it
  EXPECT_EQ(filter.apply(v, 10.0), Twist::Zero());
  EXPECT_LT((filter.apply(v, 10.5) - 0.5 * v).norm(), 1e-15);
  EXPECT_LT((filter.apply(v, 10.25) - 0.25 * v).norm(), 1e-15);
  EXPECT_EQ(filter.apply(v, 11.2), v);
  EXPECT_EQ(filter.apply(v, 9.0), Twist::Zero());  // a time before the restart is not a negative command
  // A second restart starts from zero again.
  filter.restartRamp(20.0);
  EXPECT_EQ(filter.apply(v, 20.0), Twist::Zero());
  EXPECT_LT((filter.apply(v, 20.5) - 0.5 * v).norm(), 1e-15);
}

TEST(CommandFilter, RampOffPassesTheCommandAtOnce) {
  CommandFilter filter(limits(0));
  filter.restartRamp(10.0);
  const Twist v = twist(0.08, -0.04, 0.02, 0.4, -0.2, 0.1);
  EXPECT_EQ(filter.apply(v, 10.0), v);
}

TEST(CommandFilter, SaturatesAfterTheRampKeepingTheDirection) {
  CommandFilter filter(limits(1.0));
  filter.restartRamp(0.0);
  const Twist v = twist(1.0, 0.5, -0.2, 2.0, 0.0, -1.0);
  const Twist out = filter.apply(v, 5.0);
  EXPECT_LE(out.head<3>().cwiseAbs().maxCoeff(), 0.1 + 1e-15);
  EXPECT_LE(out.tail<3>().cwiseAbs().maxCoeff(), 0.5 + 1e-15);
  EXPECT_NEAR(out.normalized().dot(v.normalized()), 1.0, 1e-15);
  EXPECT_LT((out - saturateTwist(v, 0.1, 0.5)).norm(), 1e-15);
  // During the ramp the scaled command is saturated too (half of v is still over the limits).
  const Twist half = filter.apply(v, 0.5);
  EXPECT_LT((half - saturateTwist(0.5 * v, 0.1, 0.5)).norm(), 1e-15);
}

TEST(CommandFilter, RefusesBadLimits) {
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  for (const double bad : {0.0, -0.1, nan, inf}) {
    TwistLimits l = limits(1.0);
    l.max_linear = bad;
    EXPECT_THROW(CommandFilter{l}, Error) << "max_linear " << bad;
    l = limits(1.0);
    l.max_angular = bad;
    EXPECT_THROW(CommandFilter{l}, Error) << "max_angular " << bad;
  }
  for (const double bad : {-1.0, nan, inf}) {
    TwistLimits l = limits(bad);
    EXPECT_THROW(CommandFilter{l}, Error) << "ramp_in_s " << bad;
  }
  EXPECT_NO_THROW(CommandFilter{limits(0)});
}
