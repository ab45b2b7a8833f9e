// The camera clock (SIMULATION.md "Time"): frames at F Hz, each command acting from its arrival, a method's cost
// after the start of its computation, on a camera that moved meanwhile.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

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

// A traced trial on the camera clock at 15 Hz with a given cost of 0.72 s, without rotation alignment.
TrialConfig cameraTrial(int max_iterations) {
  TrialConfig cfg;
  cfg.max_iterations = max_iterations;
  cfg.record_trace = true;
  cfg.rotation_alignment = false;
  cfg.clock = SimClock::parse("camera:15");
  cfg.clock.cost_s = 0.72;
  return cfg;
}

// The oracle, remembering the camera pose of every frame it was shown.
class RecordingOracle final : public ServoMethod {
 public:
  explicit RecordingOracle(const World& w) : oracle_(w.scene, w.camera) {}
  std::string name() const override { return "recording"; }
  void setDesired(const Frame& d, uint64_t seed) override { oracle_.setDesired(d, seed); }
  MethodStep match(const Frame& f) override {
    seen.push_back(*f.ground_truth_wMc);
    return oracle_.match(f);
  }
  std::vector<Pose> seen;

 private:
  OracleMethod oracle_;
};

// A few centimetres and degrees from the goal, where the law works linearly.
Pose nearGoal() {
  Pose p = rollAboutOpticalAxis(desiredCameraPose(), 0.1);
  p.translation() += Eigen::Vector3d(0.03, -0.02, 0.05);
  return p;
}

double poseDistance(const Pose& a, const Pose& b) { return (a.matrix() - b.matrix()).cwiseAbs().maxCoeff(); }

Twist someTwist() {
  Twist v;
  v << 0.1, -0.05, 0.02, 0.03, -0.01, 0.2;
  return v;
}

}  // namespace

TEST(CameraClock, Parsing) {
  EXPECT_EQ(SimClock::parse("camera").mode, SimClock::Mode::Camera);
  EXPECT_EQ(SimClock::parse("camera").fps, 15.0);
  EXPECT_EQ(SimClock::parse("camera").toString(), "camera:15");
  EXPECT_EQ(SimClock::parse("camera:30").fps, 30.0);
  EXPECT_EQ(SimClock::parse("camera:29.97").toString(), "camera:29.97");
  EXPECT_LT(SimClock::parse("camera").cost_s, 0);  // measured unless given
  EXPECT_THROW(SimClock::parse("camera:"), Error);
  EXPECT_THROW(SimClock::parse("camera:0"), Error);
  EXPECT_THROW(SimClock::parse("camera:15x"), Error);
  EXPECT_LT(SimClock::parseCost("measured"), 0);
  EXPECT_EQ(SimClock::parseCost("0.72"), 0.72);
  EXPECT_EQ(SimClock::parseCost("0"), 0.0);
  EXPECT_THROW(SimClock::parseCost("-1"), Error);
  EXPECT_THROW(SimClock::parseCost("fast"), Error);
  SimClock c = SimClock::parse("camera");
  EXPECT_EQ(c.cost(0.3, false), 0.3);
  EXPECT_EQ(c.cost(0.3, true), 0.3);
  c.coarse_cost_s = 0.025;  // the coarse phase given, the tiled one measured
  EXPECT_EQ(c.cost(0.3, true), 0.025);
  EXPECT_EQ(c.cost(0.3, false), 0.3);
  c.cost_s = 0.72;
  EXPECT_EQ(c.cost(0.3, false), 0.72);
  EXPECT_EQ(c.cost(0.3, true), 0.025);
  c.coarse_cost_s = -1;  // not given: the coarse phase costs what the tiled one does
  EXPECT_EQ(c.cost(0.3, true), 0.72);
}

// The synchronous loop at the DINOv3-S bf16 cost: each computation runs on the newest frame at the end of the
// previous one; at a cost shorter than the frame period it waits for the next frame.
TEST(CameraClock, MethodOfKnownCostSeesTheNewestFrame) {
  struct Want {
    int frame;
    double start;
  };
  const auto check = [](double cost, const std::vector<Want>& want) {
    CameraTimeline t(15.0, Pose::Identity());
    for (size_t k = 0; k < want.size(); ++k) {
      const CameraTimeline::Slot s = t.nextSlot();
      EXPECT_EQ(s.frame, want[k].frame) << "cost " << cost << " iteration " << k;
      EXPECT_DOUBLE_EQ(s.frame_time, want[k].frame / 15.0);
      EXPECT_NEAR(s.start, want[k].start, 1e-12) << "cost " << cost << " iteration " << k;
      t.deliver(Twist::Zero(), cost);
    }
  };
  // 0.72 s = 10.8 frame periods: frames 0, 10 (at 0.667 s, 0.053 s old when its computation starts), 21, 32, 43, 54
  // (exactly due at 3.6 s: the newest).
  check(0.72, {{0, 0}, {10, 0.72}, {21, 1.44}, {32, 2.16}, {43, 2.88}, {54, 3.6}, {64, 4.32}});
  check(0.1, {{0, 0}, {1, 0.1}, {3, 0.2}, {4, 0.3}, {6, 0.4}});  // 1.5 periods
  check(0.02, {{0, 0}, {1, 1 / 15.0}, {2, 2 / 15.0}});           // waits for each frame
  check(0.0, {{0, 0}, {1, 1 / 15.0}, {2, 2 / 15.0}});
}

TEST(CameraClock, CommandActsFromItsArrivalOn) {
  const Pose start = desiredCameraPose();
  CameraTimeline t(15.0, start);
  EXPECT_EQ(t.nextSlot().frame, 0);
  const Twist u = someTwist();
  t.deliver(u, 0.5);
  EXPECT_NEAR(t.cycleEnd(), 0.5, 1e-15);
  EXPECT_EQ(poseDistance(t.poseAt(0.4), start), 0.0);  // not yet arrived: the robot is at rest
  EXPECT_EQ(poseDistance(t.poseAt(0.5), start), 0.0);
  EXPECT_LT(poseDistance(t.poseAt(1.0), integrateBodyTwist(start, u, 0.5)), 1e-12);
  // The next computation runs on frame 7 (0.467 s), still at rest; its command replaces u at 1.0 s.
  const CameraTimeline::Slot s = t.nextSlot();
  EXPECT_EQ(s.frame, 7);
  EXPECT_EQ(poseDistance(s.wMc, start), 0.0);
  const Twist w = -2 * u;
  t.deliver(w, 0.5);
  const Pose at_arrival = integrateBodyTwist(start, u, 0.5);
  EXPECT_LT(poseDistance(t.poseAt(1.2), integrateBodyTwist(at_arrival, w, 0.2)), 1e-12);
  // Frame 15 (1.0 s) sees the camera where u took it; it starts at 1.0 s, when w arrives.
  const CameraTimeline::Slot s2 = t.nextSlot();
  EXPECT_EQ(s2.frame, 15);
  EXPECT_LT(poseDistance(s2.wMc, at_arrival), 1e-12);
}

// A trial on the camera clock: the oracle at 0.72 s sees frame 10 with the camera still where it started (the first
// command arrives at 0.72 s), frame 21 with the camera moved by the first command since its arrival; deterministic.
TEST(CameraClock, TrialFramesAreTheNewestAndCommandsActLate) {
  const auto& w = world();
  const TrialConfig cfg = cameraTrial(8);
  RecordingOracle m(w);
  const Pose start = nearGoal();
  const TrialResult r = runTrial(m, w.desired(), w.desired_wMc, w.renderer, start, 1, cfg);
  ASSERT_EQ(r.iterations, 8);
  ASSERT_EQ(m.seen.size(), 8u);
  const std::vector<int> frames = {0, 10, 21, 32, 43, 54, 64, 75};
  for (size_t k = 0; k < frames.size(); ++k) {
    EXPECT_EQ(r.trace[k].frame, frames[k]);
    EXPECT_DOUBLE_EQ(r.trace[k].frame_t, frames[k] / 15.0);
    EXPECT_NEAR(r.trace[k].arrival_t, 0.72 * static_cast<double>(k + 1), 1e-12);
  }
  EXPECT_EQ(poseDistance(m.seen[0], start), 0.0);
  EXPECT_EQ(poseDistance(m.seen[1], start), 0.0);
  EXPECT_FALSE(r.trace[0].command.isZero());
  EXPECT_LT(poseDistance(m.seen[2], integrateBodyTwist(start, r.trace[0].command, 1.4 - 0.72)), 1e-12);
  EXPECT_NEAR(r.sim_time_s, 0.72 * 8, 1e-12);
  EXPECT_EQ(r.frames, 76);
  double age = 0;  // arrival minus capture, per command
  for (const auto& t : r.trace) age += t.arrival_t - t.frame_t;
  EXPECT_NEAR(r.latency_s, age / 8, 1e-12);
  RecordingOracle again(w);
  const TrialResult r2 = runTrial(again, w.desired(), w.desired_wMc, w.renderer, start, 1, cfg);
  EXPECT_EQ(r2.et_cm, r.et_cm);
  EXPECT_EQ(r2.er_deg, r.er_deg);
}

// At zero cost the camera clock is the fixed clock at 1/F: same trajectory (to rounding of the frame times), same
// ending, and time-to-goal counted in the same simulated seconds.
TEST(CameraClock, ZeroCostIsTheFixedClock) {
  const auto& w = world();
  TrialConfig fixed;
  fixed.max_iterations = 120;
  fixed.record_trace = true;
  fixed.ibvs.gain = 0.5;  // reaches the goal within the 120 iterations
  TrialConfig camera = fixed;
  camera.clock = SimClock::parse("camera:15");
  camera.clock.cost_s = 0;
  OracleMethod a(w.scene, w.camera), b(w.scene, w.camera);
  const TrialResult rf = runTrial(a, w.desired(), w.desired_wMc, w.renderer, nearGoal(), 2, fixed);
  const TrialResult rc = runTrial(b, w.desired(), w.desired_wMc, w.renderer, nearGoal(), 2, camera);
  ASSERT_EQ(rf.iterations, rc.iterations);
  EXPECT_EQ(rf.stop_reason, rc.stop_reason);
  for (size_t k = 0; k < rf.trace.size(); ++k) {
    EXPECT_NEAR(rf.trace[k].et_cm, rc.trace[k].et_cm, 1e-7) << k;
    EXPECT_NEAR(rf.trace[k].er_deg, rc.trace[k].er_deg, 1e-7) << k;
    EXPECT_EQ(rc.trace[k].frame, static_cast<int>(k));
    EXPECT_EQ(rf.trace[k].frame, -1);  // the other clocks trace no frames
  }
  EXPECT_NEAR(rf.sim_time_s, rf.iterations / 15.0, 1e-9);
  EXPECT_NEAR(rc.sim_time_s, rf.sim_time_s, 1e-9);
  EXPECT_EQ(rc.latency_s, 0.0);
  ASSERT_TRUE(rf.converged);
  EXPECT_GT(rf.goal_time_s, 0);
  EXPECT_LT(rf.goal_time_s, rf.sim_time_s);
  EXPECT_NEAR(rc.goal_time_s, rf.goal_time_s, 1e-9);
}

// The multi-rate schedule: the method back to back on the newest frame, each result taken on the first frame at or
// after its arrival; the law on every frame in between.
TEST(MultiRateClock, MethodOfKnownCostComputesOnTheNewestFrame) {
  struct Want {
    int taken_at;  // the frame the result is taken on
    int frame;     // the frame it was computed on
    double start;
  };
  const auto check = [](double cost, int frames, const std::vector<Want>& want) {
    RefreshSchedule s(15.0);
    std::vector<Want> got;
    for (int j = 0; j < frames; ++j) {
      for (int pass = 0; pass < 2; ++pass) {  // a zero cost is taken on the frame it started on
        if (const auto r = s.resultAt(j)) {
          got.push_back({j, r->frame, r->start});
          s.taken();
        }
        if (pass == 0 && s.startAt(j)) s.setCost(cost);
      }
    }
    ASSERT_EQ(got.size(), want.size()) << "cost " << cost;
    for (size_t k = 0; k < want.size(); ++k) {
      EXPECT_EQ(got[k].taken_at, want[k].taken_at) << "cost " << cost << " result " << k;
      EXPECT_EQ(got[k].frame, want[k].frame) << "cost " << cost << " result " << k;
      EXPECT_NEAR(got[k].start, want[k].start, 1e-12) << "cost " << cost << " result " << k;
    }
  };
  // 0.72 s: computed on frames 0, 10, 21, 32 (as the synchronous loop), each taken on the frame after its arrival
  // (0.72 s lies between frames 10 and 11), the law running on all 45 frames.
  check(0.72, 45, {{11, 0, 0}, {22, 10, 0.72}, {33, 21, 1.44}, {44, 32, 2.16}});
  check(0.0, 3, {{0, 0, 0}, {1, 1, 1 / 15.0}, {2, 2, 2 / 15.0}});  // the zero-cost loop at F
  // 1.5 periods: 0.1 s falls between frames 1 and 2, 0.2 s is frame 3 exactly.
  check(0.1, 7, {{2, 0, 0}, {3, 1, 0.1}, {5, 3, 0.2}, {6, 4, 0.3}});
}

// A multi-rate trial with the oracle at the DINOv3-S bf16 cost and the robot's gain: the law runs on every frame
// with tracked points, refreshes come from older frames, and it converges where the synchronous loop at the same
// cost and gain does not; deterministic.
TEST(MultiRateClock, TrialRunsTheLawOnEveryFrameAndConvergesAtTheRobotsGain) {
  const auto& w = world();
  TrialConfig cfg = cameraTrial(600);
  cfg.ibvs.gain = 2.0;
  cfg.ibvs.ema_alpha = 0.4;
  TrialConfig multi = cfg;
  multi.loop = TrialConfig::Loop::MultiRate;
  Pose start = rollAboutOpticalAxis(desiredCameraPose(), 0.2);
  start.translation() += Eigen::Vector3d(0.06, -0.04, 0.1);
  OracleMethod a(w.scene, w.camera), b(w.scene, w.camera);
  const TrialResult sync = runTrial(a, w.desired(), w.desired_wMc, w.renderer, start, 3, cfg);
  const TrialResult mr = runTrial(b, w.desired(), w.desired_wMc, w.renderer, start, 3, multi);
  EXPECT_FALSE(sync.converged) << sync.stop_reason;  // 2.0 x 0.72 s > 1: the delayed loop is unstable
  ASSERT_TRUE(mr.converged) << mr.stop_reason;
  EXPECT_LT(mr.et_cm, 0.1);
  ASSERT_GT(mr.iterations, 30);
  EXPECT_EQ(mr.frames, mr.iterations);
  EXPECT_GT(mr.refreshes, 1);
  EXPECT_EQ(mr.refresh_failures, 0);
  EXPECT_NEAR(mr.sim_time_s, mr.iterations / 15.0, 1e-12);
  // Frame by frame: no command before the first refresh (taken on frame 11), refreshes from older frames after it.
  for (const IterationTrace& t : mr.trace) {
    EXPECT_EQ(t.frame, t.iteration);
    if (t.frame < 11) {
      EXPECT_EQ(t.source_frame, -1);
      EXPECT_TRUE(t.command.isZero());
    } else {
      EXPECT_GE(t.source_frame, 0);
      EXPECT_LT(t.source_frame, t.frame);
      EXPECT_LE(t.frame - t.source_frame, 11 + 11);  // at most two computations old
    }
  }
  EXPECT_GT(mr.refresh_age_s, 0.72);  // the refresh's frame is older than one cost when it is taken
  EXPECT_LT(mr.refresh_age_s, 2 * 0.72 + 2 / 15.0);
  OracleMethod c(w.scene, w.camera);
  const TrialResult again = runTrial(c, w.desired(), w.desired_wMc, w.renderer, start, 3, multi);
  EXPECT_EQ(again.iterations, mr.iterations);
  EXPECT_EQ(again.et_cm, mr.et_cm);
  EXPECT_EQ(again.er_deg, mr.er_deg);
}

// The oracle's steps reported as a scheduled tiled pass that encoded `tiles` of 36.
class ScheduledTiles : public ServoMethod {
 public:
  ScheduledTiles(ServoMethod& inner, int tiles) : inner_(inner), tiles_(tiles) {}
  std::string name() const override { return "scheduled-tiles"; }
  void setDesired(const Frame& desired, uint64_t seed) override { inner_.setDesired(desired, seed); }
  MethodStep match(const Frame& current) override {
    MethodStep s = inner_.match(current);
    s.phase = Phase::Tiled;
    s.tiles = tiles_;
    s.tiles_total = 36;
    return s;
  }

 private:
  ServoMethod& inner_;
  int tiles_;
};

// A given tiled cost is the full pass's: a pass that encoded 9 of 36 tiles is charged a quarter of it (0.18 s), so
// the multi-rate loop takes its first refresh on frame 3 (0.2 s), not 11; the trace says how many tiles it encoded.
TEST(MultiRateClock, AScheduledPassIsChargedItsShareOfTheGivenTiledCost) {
  const auto& w = world();
  TrialConfig cfg = cameraTrial(40);
  cfg.loop = TrialConfig::Loop::MultiRate;
  Pose start = desiredCameraPose();
  start.translation() += Eigen::Vector3d(0.03, -0.02, 0.05);
  for (const int tiles : {36, 9}) {
    OracleMethod oracle(w.scene, w.camera);
    ScheduledTiles method(oracle, tiles);
    const TrialResult r = runTrial(method, w.desired(), w.desired_wMc, w.renderer, start, 3, cfg);
    ASSERT_FALSE(r.trace.empty());
    int first = -1;
    for (const IterationTrace& t : r.trace) {
      EXPECT_EQ(t.tiles, tiles);
      if (first < 0 && t.source_frame >= 0) first = t.frame;
    }
    EXPECT_EQ(first, tiles == 36 ? 11 : 3) << tiles << " tiles";
    EXPECT_EQ(r.tiles_computed, tiles * r.tiled_steps);
  }
}

TEST(MultiRateClock, NeedsTheCameraClock) {
  const auto& w = world();
  TrialConfig cfg;
  cfg.loop = TrialConfig::Loop::MultiRate;
  OracleMethod m(w.scene, w.camera);
  EXPECT_THROW(runTrial(m, w.desired(), w.desired_wMc, w.renderer, desiredCameraPose(), 1, cfg), Error);
}
