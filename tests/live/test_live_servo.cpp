#include <algorithm>
#include <cmath>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "artvs/core/error.h"
#include "artvs/live/live_servo.h"

using namespace artvs;

namespace {

constexpr double kPeriod = 1.0 / 15;

// What the fake method does; shared with the test so it can change behaviour mid-run.
struct FakeBehaviour {
  std::optional<int> rotation;  // alignRotation's answer
  double rectified_tilt = -1;   // and the tilt it says it undid
  Frame desired;                // the desired frame the method was given
  bool throw_in_match = false;
  bool no_matches = false;
  Correspondences matches;
  int set_desired_calls = 0, align_calls = 0, match_calls = 0;
  uint64_t seed = 0;
  std::vector<std::optional<cv::Rect2d>> align_rois, match_rois;  // the boxes the frames carried
};

class FakeMethod : public ServoMethod {
 public:
  explicit FakeMethod(std::shared_ptr<FakeBehaviour> behaviour) : b_(std::move(behaviour)) {}
  std::string name() const override { return "fake"; }
  void setDesired(const Frame& desired, uint64_t seed) override {
    ++b_->set_desired_calls;
    b_->desired = desired;
    b_->seed = seed;
  }
  std::optional<RotationAlignment> alignRotation(const Frame& current) override {
    ++b_->align_calls;
    b_->align_rois.push_back(current.roi);
    if (!b_->rotation) return std::nullopt;
    RotationAlignment a;
    a.angle = *b_->rotation;
    a.rectified_tilt = b_->rectified_tilt;
    return a;
  }
  MethodStep match(const Frame& current) override {
    ++b_->match_calls;
    b_->match_rois.push_back(current.roi);
    if (b_->throw_in_match) throw std::runtime_error("fake backbone failure");
    MethodStep s;
    if (!b_->no_matches) s.matches = b_->matches;
    s.candidates = static_cast<int>(s.matches.size());
    return s;
  }

 private:
  std::shared_ptr<FakeBehaviour> b_;
};

CameraIntrinsics camera() { return {500, 500, 160, 120, 320, 240}; }

Frame frame() {
  return {cv::Mat(240, 320, CV_8UC3, cv::Scalar(90, 90, 90)), cv::Mat(240, 320, CV_32F, cv::Scalar(0.5)), std::nullopt};
}

// A square of five points (corners and centre); the desired points are shifted by `offset` pixels.
Correspondences square(const Eigen::Vector2d& offset) {
  Correspondences c;
  for (const Eigen::Vector2d& p : {Eigen::Vector2d(120, 80), Eigen::Vector2d(200, 80), Eigen::Vector2d(200, 160),
                                   Eigen::Vector2d(120, 160), Eigen::Vector2d(160, 120)}) {
    Correspondence m;
    m.current = p;
    m.desired = p + offset;
    c.push_back(m);
  }
  return c;
}

LiveServoConfig config() {
  LiveServoConfig c;
  c.limits.max_linear = 0.1;
  c.limits.max_angular = 0.5;
  c.limits.ramp_in_s = 0;
  c.roll_speed = 0.3;
  c.nominal_period = kPeriod;
  c.ibvs.ema_alpha = 1.0;  // no smoothing: the law gives the same command for the same error every frame
  return c;
}

struct Rig {
  std::shared_ptr<FakeBehaviour> fake = std::make_shared<FakeBehaviour>();
  std::unique_ptr<LiveServo> servo;
  int k = 0;  // next frame index, at t = k / 15

  explicit Rig(const LiveServoConfig& c, std::optional<int> rotation = std::nullopt) {
    fake->rotation = rotation;
    fake->matches = square({4, -3});
    servo = std::make_unique<LiveServo>(std::make_unique<FakeMethod>(fake), c);
    servo->setDesired(frame());
    servo->start();
  }
  double t() const { return k * kPeriod; }
  LiveOutput next() {
    const LiveOutput out = servo->step(frame(), camera(), t());
    ++k;
    return out;
  }
};

bool withinLimits(const Twist& v, double max_linear, double max_angular) {
  return v.allFinite() && v.head<3>().cwiseAbs().maxCoeff() <= max_linear + 1e-15 &&
         v.tail<3>().cwiseAbs().maxCoeff() <= max_angular + 1e-15;
}

}  // namespace

TEST(LiveServo, RefusesToStartWithoutADesiredImage) {
  auto fake = std::make_shared<FakeBehaviour>();
  LiveServo servo(std::make_unique<FakeMethod>(fake), config());
  EXPECT_FALSE(servo.hasDesired());
  EXPECT_THROW(servo.start(), Error);
  EXPECT_THROW(servo.setDesired(Frame{}), Error);
  EXPECT_FALSE(servo.hasDesired());
  EXPECT_FALSE(servo.running());
  // Not started: frames give zero and the method is not asked.
  const LiveOutput out = servo.step(frame(), camera(), 0);
  EXPECT_EQ(out.command, Twist::Zero());
  EXPECT_EQ(out.report.state, LiveState::Idle);
  EXPECT_EQ(fake->match_calls + fake->set_desired_calls, 0);
}

TEST(LiveServo, RefusesBadConstruction) {
  EXPECT_THROW(LiveServo(nullptr, config()), Error);
  LiveServoConfig c = config();
  c.max_iterations = 0;
  EXPECT_THROW(LiveServo(std::make_unique<FakeMethod>(std::make_shared<FakeBehaviour>()), c), Error);
  c = config();
  c.roll_speed = 0;
  EXPECT_THROW(LiveServo(std::make_unique<FakeMethod>(std::make_shared<FakeBehaviour>()), c), Error);
  c = config();
  c.limits.max_linear = -1;
  EXPECT_THROW(LiveServo(std::make_unique<FakeMethod>(std::make_shared<FakeBehaviour>()), c), Error);
}

TEST(LiveServo, StateNames) {
  EXPECT_STREQ(liveStateName(LiveState::Idle), "idle");
  EXPECT_STREQ(liveStateName(LiveState::Aligning), "aligning");
  EXPECT_STREQ(liveStateName(LiveState::Servoing), "servoing");
  EXPECT_STREQ(liveStateName(LiveState::Converged), "converged");
  EXPECT_STREQ(liveStateName(LiveState::Grasping), "grasping");
  EXPECT_STREQ(liveStateName(LiveState::Done), "done");
  EXPECT_STREQ(liveStateName(LiveState::Stopped), "stopped");
}

TEST(LiveServo, FirstFrameHandsTheDesiredImageAndSeedToTheMethod) {
  LiveServoConfig c = config();
  c.seed = 42;
  Rig rig(c);
  EXPECT_TRUE(rig.servo->running());
  const LiveOutput out = rig.next();
  EXPECT_EQ(rig.fake->set_desired_calls, 1);
  EXPECT_EQ(rig.fake->seed, 42u);
  EXPECT_EQ(rig.fake->align_calls, 1);
  EXPECT_EQ(rig.fake->match_calls, 0);  // the start frame only aligns
  EXPECT_EQ(out.command, Twist::Zero());
  EXPECT_EQ(out.report.state, LiveState::Servoing);
  EXPECT_EQ(out.report.rotation_deg, -1);  // the method did not align
}

// Eye-in-hand: the desired frame reaches the method with its depth and the live camera's intrinsics (what the
// depth-rectified alignment needs), and the report says which tilt the alignment undid.
TEST(LiveServo, DesiredFrameKeepsItsDepthAndGetsTheCameraAndTheReportNamesTheTilt) {
  Rig rig(config(), 0);
  rig.fake->rectified_tilt = 23.5;
  const LiveOutput out = rig.next();
  ASSERT_EQ(rig.fake->set_desired_calls, 1);
  EXPECT_FALSE(rig.fake->desired.depth.empty());
  ASSERT_TRUE(rig.fake->desired.camera.has_value());
  EXPECT_EQ(rig.fake->desired.camera->fx, camera().fx);
  EXPECT_EQ(out.report.rotation_deg, 0);
  EXPECT_EQ(out.report.align_tilt_deg, 23.5);
  // A desired image alone: the method gets no depth, and an alignment that could not rectify reports -1.
  rig.servo->setDesired(Frame(frame().image, cv::Mat()));
  rig.fake->rectified_tilt = -1;
  rig.servo->start();
  EXPECT_EQ(rig.next().report.align_tilt_deg, -1);
  EXPECT_TRUE(rig.fake->desired.depth.empty());
}

TEST(LiveServo, CommandedAlignmentRollsTheCameraByMinusTheAngle) {
  LiveServoConfig c = config();
  Rig rig(c, 90);
  double rolled = 0;
  int aligning = 0;
  LiveOutput out = rig.next();
  EXPECT_EQ(out.report.state, LiveState::Aligning);
  EXPECT_EQ(out.report.rotation_deg, 90);
  EXPECT_TRUE(rig.servo->running());
  while (out.report.state == LiveState::Aligning && rig.k < 1000) {
    ++aligning;
    // A pure roll about the optical axis, at most roll_speed.
    EXPECT_EQ(out.command.head<5>(), (Eigen::Matrix<double, 5, 1>::Zero()));
    EXPECT_LE(out.command[5], 0);
    EXPECT_LE(std::abs(out.command[5]), 0.3 + 1e-15);
    EXPECT_TRUE(out.has_command);
    EXPECT_FALSE(out.alignment_roll_rad.has_value());
    rolled += out.command[5] * kPeriod;  // the robot executes it until the next frame
    out = rig.next();
  }
  // pi/2 at 0.3 rad/s and 15 Hz: 78 full-speed frames and one shorter.
  EXPECT_EQ(aligning, 79);
  EXPECT_NEAR(rolled, -M_PI / 2, 1e-6);
  EXPECT_EQ(out.report.state, LiveState::Servoing);
  EXPECT_EQ(out.command, Twist::Zero());  // the frame that ends the roll is not a servo frame
  EXPECT_EQ(out.report.rotation_deg, 90);
  EXPECT_EQ(rig.fake->match_calls, 0);
  EXPECT_EQ(out.report.iteration, 0);  // alignment frames are no servo iterations
  // Servoing follows on the next frame.
  out = rig.next();
  EXPECT_EQ(rig.fake->match_calls, 1);
  EXPECT_EQ(out.report.iteration, 1);
  EXPECT_EQ(out.report.matches, 5);
}

TEST(LiveServo, CommandedAlignmentTakesTheShorterWayAndTheAngularLimit) {
  LiveServoConfig c = config();
  c.limits.max_angular = 0.2;  // below roll_speed: the limit wins
  Rig rig(c, 270);             // -270 degrees is the same as +90
  double rolled = 0;
  LiveOutput out = rig.next();
  while (out.report.state == LiveState::Aligning && rig.k < 1000) {
    EXPECT_GE(out.command[5], 0);
    EXPECT_LE(out.command[5], 0.2 + 1e-15);
    rolled += out.command[5] * kPeriod;
    out = rig.next();
  }
  EXPECT_NEAR(rolled, M_PI / 2, 1e-6);
  EXPECT_EQ(out.report.state, LiveState::Servoing);
  EXPECT_EQ(out.report.rotation_deg, 270);
}

TEST(LiveServo, CommandedAlignmentFollowsIrregularFrameTimes) {
  Rig rig(config(), 90);
  // Frame intervals vary by +-30 %: progress is the previous command times the real interval.
  double t = 0, rolled = 0, prev_wz = 0, prev_t = 0;
  LiveOutput out;
  for (int k = 0; k < 1000; ++k) {
    out = rig.servo->step(frame(), camera(), t);
    rolled += prev_wz * (t - prev_t);
    if (out.report.state != LiveState::Aligning) break;
    prev_wz = out.command[5];
    prev_t = t;
    t += kPeriod * (1 + 0.3 * std::sin(1.7 * k));
  }
  EXPECT_EQ(out.report.state, LiveState::Servoing);
  EXPECT_NEAR(rolled, -M_PI / 2, config().roll_tolerance_rad + 1e-9);
}

TEST(LiveServo, CommandedAlignmentSizesTheLastStepForTheRealFrameRate) {
  // Frames at 30 Hz while the nominal period is 1/15 s: pi/2 at 0.3 rad/s is 157.08 frames, so 157 full-speed
  // frames and one short one sized for the measured 1/30 s interval (a tolerance below the 0.8 mrad left over).
  LiveServoConfig c = config();
  c.roll_tolerance_rad = 1e-6;
  Rig rig(c, 90);
  double rolled = 0;
  int aligning = 0;
  LiveOutput out;
  for (int k = 0; k < 1000; ++k) {
    out = rig.servo->step(frame(), camera(), k / 30.0);
    if (out.report.state != LiveState::Aligning) break;
    ++aligning;
    rolled += out.command[5] / 30.0;
  }
  EXPECT_EQ(aligning, 158);
  EXPECT_NEAR(rolled, -M_PI / 2, 1e-6);
}

TEST(LiveServo, FaultDuringTheRollGivesZeroAndTheNextFrameRollsOn) {
  Rig rig(config(), 90);
  for (int i = 0; i < 5; ++i) rig.next();
  LiveOutput out = rig.servo->fault("no_fresh_frame", rig.t());
  EXPECT_EQ(out.command, Twist::Zero());
  EXPECT_EQ(out.report.fault, "no_fresh_frame");
  EXPECT_EQ(out.report.state, LiveState::Aligning);
  out = rig.next();
  EXPECT_EQ(out.report.fault, "");
  EXPECT_EQ(out.report.state, LiveState::Aligning);
  EXPECT_LT(out.command[5], 0);
}

// A fault stops the robot: the roll commanded before it is not counted as executed over the fault's duration, so
// the roll still totals -pi/2 when the frames return after a 2 s gap.
TEST(LiveServo, FaultDuringTheRollDoesNotCountAsRolled) {
  Rig rig(config(), 90);
  double rolled = 0;
  LiveOutput out;
  for (int i = 0; i < 10; ++i) {
    out = rig.next();
    rolled += out.command[5] * kPeriod;
  }
  rig.servo->fault("no_fresh_frame", rig.t());  // zero sent one period after the last command; frames resume 2 s later
  rig.k += 30;
  out = rig.next();
  while (out.report.state == LiveState::Aligning && rig.k < 2000) {
    rolled += out.command[5] * kPeriod;
    out = rig.next();
  }
  EXPECT_EQ(out.report.state, LiveState::Servoing);
  EXPECT_NEAR(rolled, -M_PI / 2, 1e-6);
}

TEST(LiveServo, RotationZeroNeedsNoRoll) {
  Rig rig(config(), 0);
  const LiveOutput out = rig.next();
  EXPECT_EQ(out.report.state, LiveState::Servoing);
  EXPECT_EQ(out.report.rotation_deg, 0);
  EXPECT_EQ(out.command, Twist::Zero());
}

TEST(LiveServo, AlignmentOffIgnoresTheMethodsAngle) {
  LiveServoConfig c = config();
  c.rotation_alignment = false;
  Rig rig(c, 90);
  const LiveOutput out = rig.next();
  EXPECT_EQ(out.report.state, LiveState::Servoing);
  EXPECT_EQ(rig.fake->align_calls, 0);
  EXPECT_EQ(out.report.rotation_deg, -1);
}

TEST(LiveServo, ExternalAlignmentHandsTheRollToTheCaller) {
  LiveServoConfig c = config();
  c.external_alignment = true;
  Rig rig(c, 90);
  LiveOutput out = rig.next();
  EXPECT_FALSE(out.has_command);
  ASSERT_TRUE(out.alignment_roll_rad.has_value());
  EXPECT_NEAR(*out.alignment_roll_rad, -M_PI / 2, 1e-15);
  EXPECT_EQ(out.command, Twist::Zero());
  EXPECT_EQ(out.report.state, LiveState::Servoing);
  EXPECT_EQ(out.report.rotation_deg, 90);
  // The caller rolled; the next frame is a servo frame with a command to publish.
  out = rig.next();
  EXPECT_TRUE(out.has_command);
  EXPECT_FALSE(out.alignment_roll_rad.has_value());
  EXPECT_EQ(rig.fake->match_calls, 1);

  Rig shorter(c, 270);
  out = shorter.next();
  ASSERT_TRUE(out.alignment_roll_rad.has_value());
  EXPECT_NEAR(*out.alignment_roll_rad, M_PI / 2, 1e-15);
}

TEST(LiveServo, ServoCommandsAreFiniteAndWithinTheLimits) {
  LiveServoConfig c = config();
  c.ibvs.gain = 20;  // the law asks for far more than the limits (clipped at 1 per component by IBVS itself)
  Rig rig(c);
  rig.fake->matches = square({30, -20});
  rig.next();
  double worst = 0;
  for (int i = 0; i < 20; ++i) {
    const LiveOutput out = rig.next();
    EXPECT_EQ(out.report.state, LiveState::Servoing);
    EXPECT_EQ(out.report.fault, "");
    EXPECT_TRUE(withinLimits(out.command, 0.1, 0.5)) << out.command.transpose();
    EXPECT_EQ(out.matches.size(), 5u);
    worst = std::max(
        {worst, out.command.head<3>().cwiseAbs().maxCoeff() / 0.1, out.command.tail<3>().cwiseAbs().maxCoeff() / 0.5});
  }
  EXPECT_NEAR(worst, 1.0, 1e-12);  // the limit was reached: saturation, not a small law
}

TEST(LiveServo, RampInStartsTheRunFromZero) {
  LiveServoConfig c = config();
  c.limits.ramp_in_s = 1.0;
  Rig rig(c);
  rig.next();  // start frame
  const double t0 = rig.t();
  std::vector<Twist> commands;
  std::vector<double> times;
  for (int i = 0; i < 30; ++i) {
    times.push_back(rig.t());
    commands.push_back(rig.next().command);
  }
  // The ramp starts at the first servo frame; after 1 s the same error gives the full command.
  EXPECT_EQ(commands[0], Twist::Zero());
  const Twist full = commands.back();
  ASSERT_GT(full.norm(), 1e-6);
  ASSERT_TRUE(withinLimits(full * 1.0001, 0.1, 0.5));  // unsaturated, so the ramp alone scales it
  for (size_t i = 0; i < commands.size(); ++i) {
    const double ramp = std::min(1.0, times[i] - t0);
    EXPECT_LT((commands[i] - ramp * full).norm(), 1e-12 * full.norm()) << "frame " << i;
  }
  EXPECT_LT(commands[5].norm(), commands[10].norm());
  EXPECT_LT(commands[10].norm(), full.norm());
}

TEST(LiveServo, MethodExceptionGivesZeroAndTheNextFrameServesAgain) {
  Rig rig(config());
  rig.next();
  const Twist good = rig.next().command;
  ASSERT_GT(good.norm(), 0);
  rig.fake->throw_in_match = true;
  LiveOutput out = rig.next();
  EXPECT_EQ(out.command, Twist::Zero());
  EXPECT_EQ(out.report.fault.rfind("method_error", 0), 0u) << out.report.fault;
  EXPECT_NE(out.report.fault.find("fake backbone failure"), std::string::npos);
  EXPECT_EQ(out.report.state, LiveState::Servoing);
  EXPECT_TRUE(rig.servo->running());
  rig.fake->throw_in_match = false;
  out = rig.next();
  EXPECT_EQ(out.report.fault, "");
  EXPECT_EQ(out.report.state, LiveState::Servoing);
  EXPECT_LT((out.command - good).norm(), 1e-12);  // ramp off: the same error gives the same command
}

TEST(LiveServo, MethodExceptionRestartsTheRamp) {
  LiveServoConfig c = config();
  c.limits.ramp_in_s = 1.0;
  Rig rig(c);
  for (int i = 0; i < 20; ++i) rig.next();
  rig.fake->throw_in_match = true;
  rig.next();
  rig.fake->throw_in_match = false;
  EXPECT_EQ(rig.next().command, Twist::Zero());  // ramp restarted at this frame
  EXPECT_GT(rig.next().command.norm(), 0);
}

TEST(LiveServo, NoMatchesStopsAfterTheFailureLimit) {
  LiveServoConfig c = config();
  c.stop.max_consecutive_failures = 3;
  Rig rig(c);
  rig.next();
  rig.fake->no_matches = true;
  for (int i = 0; i < 2; ++i) {
    const LiveOutput out = rig.next();
    EXPECT_EQ(out.command, Twist::Zero());
    EXPECT_EQ(out.report.state, LiveState::Servoing) << "failure " << i + 1;
    EXPECT_NE(out.report.fault, "");  // says why the command is zero
    EXPECT_EQ(out.report.matches, 0);
  }
  // A good frame in between resets the count.
  rig.fake->no_matches = false;
  EXPECT_GT(rig.next().command.norm(), 0);
  rig.fake->no_matches = true;
  for (int i = 0; i < 2; ++i) EXPECT_EQ(rig.next().report.state, LiveState::Servoing);
  const LiveOutput out = rig.next();
  EXPECT_EQ(out.command, Twist::Zero());
  EXPECT_EQ(out.report.state, LiveState::Stopped);
  EXPECT_EQ(out.report.stop_reason, "no_matches");
  EXPECT_FALSE(rig.servo->running());
  // Stopped: zero from now on, the method is not asked again.
  const int calls = rig.fake->match_calls;
  rig.fake->no_matches = false;
  const LiveOutput after = rig.next();
  EXPECT_EQ(after.command, Twist::Zero());
  EXPECT_EQ(after.report.state, LiveState::Stopped);
  EXPECT_EQ(rig.fake->match_calls, calls);
}

TEST(LiveServo, TooFewPointsIsAFailure) {
  LiveServoConfig c = config();
  c.stop.max_consecutive_failures = 2;
  Rig rig(c);
  rig.fake->matches.resize(3);  // fewer than ibvs.min_points
  rig.next();
  LiveOutput out = rig.next();
  EXPECT_EQ(out.command, Twist::Zero());
  EXPECT_EQ(out.report.matches, 3);
  EXPECT_NE(out.report.fault, "");
  out = rig.next();
  EXPECT_EQ(out.report.stop_reason, "no_matches");
}

TEST(LiveServo, MaxIterationsStopsTheRun) {
  LiveServoConfig c = config();
  c.max_iterations = 3;
  Rig rig(c);
  rig.next();
  EXPECT_EQ(rig.next().report.state, LiveState::Servoing);
  EXPECT_EQ(rig.next().report.state, LiveState::Servoing);
  const LiveOutput out = rig.next();
  EXPECT_EQ(out.report.state, LiveState::Stopped);
  EXPECT_EQ(out.report.stop_reason, "max_iterations");
  EXPECT_EQ(out.report.iteration, 3);
  EXPECT_EQ(rig.next().command, Twist::Zero());
}

TEST(LiveServo, ExternalFaultGivesZeroAndRestartsTheRamp) {
  LiveServoConfig c = config();
  c.limits.ramp_in_s = 1.0;
  Rig rig(c);
  for (int i = 0; i < 20; ++i) rig.next();
  const Twist full = rig.next().command;
  ASSERT_GT(full.norm(), 0);
  LiveOutput out = rig.servo->fault("no_fresh_frame", rig.t());
  EXPECT_EQ(out.command, Twist::Zero());
  EXPECT_EQ(out.report.fault, "no_fresh_frame");
  EXPECT_EQ(rig.servo->report().fault, "no_fresh_frame");
  EXPECT_EQ(out.report.state, LiveState::Servoing);  // a fault is not the end of the run
  // Frames return: from zero again, then the fault is cleared.
  out = rig.next();
  EXPECT_EQ(out.command, Twist::Zero());
  EXPECT_EQ(out.report.fault, "");
  rig.k += 5;  // the next frame is 6 frames = 0.4 s after the ramp restarted
  out = rig.next();
  EXPECT_LT((out.command - 0.4 * full).norm(), 1e-12 * full.norm() + 1e-15);
}

TEST(LiveServo, ReplacingTheDesiredImageStopsTheRunAndStartRestartsIt) {
  Rig rig(config());
  rig.next();
  rig.next();
  rig.servo->setDesired(frame());
  EXPECT_EQ(rig.servo->report().state, LiveState::Stopped);
  EXPECT_EQ(rig.servo->report().stop_reason, "desired_replaced");
  EXPECT_EQ(rig.next().command, Twist::Zero());
  rig.servo->start();
  EXPECT_EQ(rig.servo->report().state, LiveState::Idle);
  EXPECT_EQ(rig.servo->report().iteration, 0);
  rig.next();
  EXPECT_EQ(rig.fake->set_desired_calls, 2);  // the new goal reached the method
  const LiveOutput out = rig.next();
  EXPECT_EQ(out.report.state, LiveState::Servoing);
  EXPECT_EQ(out.report.iteration, 1);
}

TEST(LiveServo, ConvergenceStartsTheGraspWithTheMedianDepth) {
  LiveServoConfig c = config();
  c.stop.early_stop_after = 1;
  c.stop.pixel_settled_iterations = 1;
  c.stop.pixel_settled_px = 100;  // the 5 px error counts as settled: converges on the first servo frame
  c.grasp.enabled = true;
  c.grasp.offset = 0.1;
  c.grasp.speed = 0.05;
  c.grasp.close_wait_s = 0.3;
  c.grasp.lift = 0.05;
  c.grasp.nominal_period = kPeriod;
  Rig rig(c);
  rig.next();
  LiveOutput out = rig.next();
  EXPECT_TRUE(out.report.converged);
  EXPECT_EQ(out.report.stop_reason, "converged_pixels");
  EXPECT_EQ(out.report.state, LiveState::Grasping);
  EXPECT_NEAR(out.report.grasp_descent_m, 0.4, 1e-12);
  EXPECT_TRUE(rig.servo->running());
  // The grasp runs on the following frames: descend 0.4 m, close once, lift 0.05 m, done.
  double descended = 0, lifted = 0;
  int closes = 0;
  for (int i = 0; i < 1000 && out.report.state == LiveState::Grasping; ++i) {
    out = rig.next();
    EXPECT_TRUE(withinLimits(out.command, 0.1, 0.5));
    if (out.close_gripper) {
      ++closes;
      EXPECT_NEAR(descended, 0.4, 1e-9);
    }
    if (out.command[2] > 0) descended += out.command[2] * kPeriod;
    if (out.command[2] < 0) lifted += out.command[2] * kPeriod;
  }
  EXPECT_EQ(closes, 1);
  EXPECT_NEAR(descended, 0.4, 1e-9);
  EXPECT_NEAR(lifted, -0.05, 1e-9);
  EXPECT_EQ(out.report.state, LiveState::Done);
  EXPECT_EQ(out.report.grasp_stage, "done");
  EXPECT_FALSE(rig.servo->running());
  EXPECT_EQ(rig.next().command, Twist::Zero());
}

TEST(LiveServo, GraspRefusedForATooLongDescent) {
  LiveServoConfig c = config();
  c.stop.early_stop_after = 1;
  c.stop.pixel_settled_iterations = 1;
  c.stop.pixel_settled_px = 100;
  c.grasp.enabled = true;
  c.grasp.offset = 0.1;
  c.grasp.max_descent = 0.3;  // 0.4 m needed
  Rig rig(c);
  rig.next();
  const LiveOutput out = rig.next();
  EXPECT_TRUE(out.report.converged);
  EXPECT_EQ(out.report.state, LiveState::Converged);
  EXPECT_EQ(out.report.fault.rfind("grasp_refused", 0), 0u) << out.report.fault;
  EXPECT_FALSE(rig.servo->running());
}

TEST(LiveServo, ConvergenceWithoutGraspEndsTheRun) {
  LiveServoConfig c = config();
  c.stop.early_stop_after = 1;
  c.stop.pixel_settled_iterations = 2;
  c.stop.pixel_settled_px = 100;
  Rig rig(c);
  rig.next();
  EXPECT_EQ(rig.next().report.state, LiveState::Servoing);  // settled once, twice needed
  const LiveOutput out = rig.next();
  EXPECT_EQ(out.report.state, LiveState::Converged);
  EXPECT_EQ(out.report.stop_reason, "converged_pixels");
  EXPECT_FALSE(rig.servo->running());
  EXPECT_EQ(rig.next().command, Twist::Zero());
}

namespace {

// A tracker that answers a script (nullopt: lost), and a detector that answers a list: the ROI mode's parts, here
// only as far as the loop needs them (tests/roi tests the real ones).
class ScriptedTracker : public BoxTracker {
 public:
  explicit ScriptedTracker(std::vector<std::optional<cv::Rect2d>> script) : script_(std::move(script)) {}
  std::string name() const override { return "scripted"; }
  void init(const cv::Mat&, const cv::Rect2d&) override {}
  std::optional<cv::Rect2d> update(const cv::Mat&) override {
    return step_ < script_.size() ? script_[step_++] : std::nullopt;
  }

 private:
  std::vector<std::optional<cv::Rect2d>> script_;
  size_t step_ = 0;
};

class OneBoxDetector : public TargetDetector {
 public:
  std::string name() const override { return "one-box"; }
  std::vector<Detection> detect(const cv::Mat&, const std::string&) override {
    if (!found) return {};
    return {{cv::Rect2d(40, 30, 100, 80), 0.9, {}}};
  }
  bool found = true;
};

}  // namespace

TEST(LiveServo, RoiModeFeedsTrackedBoxesAndALossIsAZeroWithItsReason) {
  LiveServoConfig c = config();
  c.stop.max_consecutive_failures = 2;
  Rig rig(c, 0);  // aligns (angle 0: no roll)
  auto detector = std::make_shared<OneBoxDetector>();
  RoiTrackingParams params;
  params.cached_frames = 0;  // no cached box: a loss shows at once
  rig.servo->setRoiTracking(std::make_unique<RoiTracking>(
      std::make_unique<ScriptedTracker>(std::vector<std::optional<cv::Rect2d>>{cv::Rect2d(50, 30, 100, 80)}), detector,
      params));
  const cv::Rect2d detected(40, 30, 100, 80);
  rig.next();  // run start: detected for the alignment
  ASSERT_EQ(rig.fake->align_rois.size(), 1u);
  EXPECT_EQ(rig.fake->align_rois[0], detected);
  const LiveOutput redetected = rig.next();  // after the alignment: detected afresh
  EXPECT_GT(redetected.command.norm(), 0);
  EXPECT_EQ(redetected.report.roi_source, "detector");
  EXPECT_EQ(redetected.report.roi, detected);
  const LiveOutput tracked = rig.next();  // then tracked
  EXPECT_GT(tracked.command.norm(), 0);
  EXPECT_EQ(tracked.report.roi_source, "tracker");
  EXPECT_EQ(tracked.report.roi, cv::Rect2d(50, 30, 100, 80));
  ASSERT_EQ(rig.fake->match_rois.size(), 2u);
  EXPECT_EQ(rig.fake->match_rois[0], detected);
  EXPECT_EQ(rig.fake->match_rois[1], cv::Rect2d(50, 30, 100, 80));
  // The tracker loses the target and the detector finds nothing: zero, the reason, the method not asked.
  detector->found = false;
  const LiveOutput lost = rig.next();
  EXPECT_EQ(lost.command, Twist::Zero());
  EXPECT_EQ(lost.report.fault.rfind("roi_lost: ", 0), 0u) << lost.report.fault;
  EXPECT_NE(lost.report.fault.find("one-box found no target"), std::string::npos) << lost.report.fault;
  EXPECT_EQ(lost.report.roi_source, "lost");
  EXPECT_FALSE(lost.report.roi);
  EXPECT_EQ(rig.fake->match_calls, 2);
  EXPECT_EQ(lost.report.state, LiveState::Servoing);
  const LiveOutput stopped = rig.next();  // the second failure in a row: the no-matches stop
  EXPECT_EQ(stopped.command, Twist::Zero());
  EXPECT_EQ(stopped.report.state, LiveState::Stopped);
  EXPECT_EQ(stopped.report.stop_reason, "no_matches");
}

TEST(LiveServo, RoiModeWaitsForAFirstDetectionBeforeAligning) {
  Rig rig(config(), 0);
  auto detector = std::make_shared<OneBoxDetector>();
  detector->found = false;
  rig.servo->setRoiTracking(std::make_unique<RoiTracking>(
      std::make_unique<ScriptedTracker>(std::vector<std::optional<cv::Rect2d>>{}), detector));
  for (int i = 0; i < 3; ++i) {
    const LiveOutput out = rig.next();
    EXPECT_EQ(out.command, Twist::Zero());
    EXPECT_EQ(out.report.fault.rfind("roi_lost: ", 0), 0u) << out.report.fault;
  }
  EXPECT_EQ(rig.fake->align_calls, 0);
  detector->found = true;
  rig.next();
  EXPECT_EQ(rig.fake->align_calls, 1);
  EXPECT_EQ(rig.fake->align_rois[0], cv::Rect2d(40, 30, 100, 80));
}
