#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "artvs/core/error.h"
#include "artvs/live/grasp.h"

using namespace artvs;

namespace {

GraspConfig config() {
  GraspConfig c;
  c.enabled = true;
  c.offset = 0.1;
  c.speed = 0.05;
  c.nominal_period = 0.1;
  c.lift = 0.05;
  c.close_wait_s = 0.3;
  c.max_descent = 0.5;
  return c;
}

}  // namespace

TEST(Grasp, DescendsCloseWaitsLiftsThenDone) {
  GraspSequence g(config(), 0.5);
  EXPECT_DOUBLE_EQ(g.descent(), 0.4);
  // The robot executes each command until the next frame, 0.1 s later: integrate what it was told.
  const double dt = 0.1;
  double descended = 0, lifted = 0, close_t = -1, lift_start_t = -1;
  int closes = 0, k = 0;
  bool done = false;
  for (; k < 1000 && !done; ++k) {
    const double t = k * dt;
    const GraspSequence::Step s = g.step(t);
    // Only ever along the optical axis, never faster than the speed.
    EXPECT_EQ(s.command.head<2>().norm() + s.command.tail<3>().norm(), 0.0);
    EXPECT_LE(std::abs(s.command[2]), 0.05 + 1e-12);
    if (s.close_gripper) {
      ++closes;
      close_t = t;
      EXPECT_NEAR(descended, 0.4, 1e-9);  // the descent is complete exactly when the gripper closes
      EXPECT_EQ(s.stage, "close");
    }
    if (s.stage == "descend") {
      EXPECT_GT(s.command[2], 0);
      EXPECT_LT(close_t, 0);
      descended += s.command[2] * dt;
    } else if (s.stage == "close") {
      EXPECT_EQ(s.command[2], 0.0);
    } else if (s.stage == "lift") {
      if (lift_start_t < 0) lift_start_t = t;
      EXPECT_LT(s.command[2], 0);
      lifted += s.command[2] * dt;
    } else {
      EXPECT_EQ(s.stage, "done");
      EXPECT_TRUE(s.done);
      EXPECT_EQ(s.command, Twist::Zero());
      done = true;
    }
    if (s.stage != "done") {
      EXPECT_FALSE(s.done);
    }
  }
  ASSERT_TRUE(done);
  EXPECT_EQ(closes, 1);
  EXPECT_NEAR(descended, 0.4, 1e-9);
  ASSERT_GE(close_t, 0);
  ASSERT_GE(lift_start_t, 0);
  EXPECT_GE(lift_start_t - close_t, 0.3 - 1e-9);  // the gripper had its close_wait_s
  EXPECT_LT(lift_start_t - close_t, 0.3 + dt);
  EXPECT_NEAR(lifted, -0.05, 1e-9);
  // At 0.05 m/s and 10 Hz: 80 descent frames, then about 0.3 s closed, then 10 lift frames.
  EXPECT_NEAR(close_t, 8.0, 1e-9);
  // Done stays done.
  const GraspSequence::Step after = g.step(k * dt);
  EXPECT_TRUE(after.done);
  EXPECT_EQ(after.command, Twist::Zero());
  EXPECT_FALSE(after.close_gripper);
}

TEST(Grasp, LastDescentStepIsShortenedToLandOnTheTarget) {
  // 0.432 m at 0.05 m/s and 0.1 s is 86.4 steps: the last is slower so the total is exact.
  GraspSequence g(config(), 0.532);
  double descended = 0;
  double last_v = -1;
  for (int k = 0; k < 200; ++k) {
    const GraspSequence::Step s = g.step(k * 0.1);
    if (s.close_gripper) break;
    descended += s.command[2] * 0.1;
    last_v = s.command[2];
  }
  EXPECT_NEAR(descended, 0.432, 1e-9);
  EXPECT_NEAR(last_v, 0.02, 1e-9);
}

TEST(Grasp, FollowsTheActualFrameIntervals) {
  // Frames at 20 Hz although the nominal period is 0.1: progress is what was commanded times the real interval.
  GraspSequence g(config(), 0.5);
  double descended = 0, prev_t = 0, prev_v = 0;
  int close_k = -1;
  for (int k = 0; k < 1000; ++k) {
    const double t = k * 0.05;
    const GraspSequence::Step s = g.step(t);
    descended += prev_v * (t - prev_t);
    if (s.close_gripper) {
      close_k = k;
      break;
    }
    prev_t = t;
    prev_v = s.command[2];
  }
  EXPECT_NEAR(descended, 0.4, 1e-9);
  // 0.4 m at 0.05 m/s is 8 s: the last step, too, is sized for the real 0.05 s interval, not the nominal 0.1 s.
  EXPECT_EQ(close_k, 160);
}

TEST(Grasp, ShortDescentTakesOneNominalPeriod) {
  // 2 mm to go before any frame interval is known: the first command is sized for nominal_period (0.1 s).
  GraspSequence g(config(), 0.102);
  const GraspSequence::Step first = g.step(0);
  EXPECT_EQ(first.stage, "descend");
  EXPECT_NEAR(first.command[2], 0.02, 1e-9);
  EXPECT_TRUE(g.step(0.1).close_gripper);
}

TEST(Grasp, RefusesBadDepthAndConfig) {
  EXPECT_THROW(GraspSequence(config(), std::numeric_limits<double>::quiet_NaN()), Error);
  EXPECT_THROW(GraspSequence(config(), std::numeric_limits<double>::infinity()), Error);
  EXPECT_THROW(GraspSequence(config(), 0.0), Error);
  EXPECT_THROW(GraspSequence(config(), -0.3), Error);
  EXPECT_THROW(GraspSequence(config(), 0.61), Error);  // 0.51 m descent > max_descent 0.5
  EXPECT_NO_THROW(GraspSequence(config(), 0.55));
  GraspConfig c = config();
  c.speed = 0;
  EXPECT_THROW(GraspSequence(c, 0.5), Error);
  c = config();
  c.nominal_period = 0;
  EXPECT_THROW(GraspSequence(c, 0.5), Error);
  c = config();
  c.lift = -0.1;
  EXPECT_THROW(GraspSequence(c, 0.5), Error);
}

TEST(Grasp, TargetCloserThanTheOffsetClosesAtOnce) {
  GraspSequence g(config(), 0.05);  // 0.05 - 0.1 < 0: no descent
  EXPECT_EQ(g.descent(), 0.0);
  const GraspSequence::Step s = g.step(0);
  EXPECT_TRUE(s.close_gripper);
  EXPECT_EQ(s.command, Twist::Zero());
}

// A fault halts the arm (zero sent): the descent commanded before it did not happen over the fault's duration, so
// the gripper still closes exactly `descent` below the start.
TEST(Grasp, HaltedStepIsNotCountedAsTravelled) {
  GraspSequence g(config(), 0.5);
  const double dt = 0.1;
  double descended = 0, t = 0;
  for (int k = 0; k < 20; ++k, t += dt) descended += g.step(t).command[2] * dt;
  g.halt(t);  // zero sent one period after the last command; then 2 s without frames
  t += 2.0;
  for (int k = 0; k < 1000; ++k, t += dt) {
    const GraspSequence::Step s = g.step(t);
    if (s.close_gripper) break;
    descended += s.command[2] * dt;
  }
  EXPECT_NEAR(descended, 0.4, 1e-9);
}
