// The live multi-rate loop (LiveLoop::MultiRate, docs/camera-rate.md): the method computes on a worker thread while
// every frame gets a command from the tracked points; a refresh computed on an older frame is brought forward to the
// newest; stale features, a failing method and a run restarted mid-computation end in zero twists with reasons.
// The method here blocks until the test releases it, so which frame each computation saw is deterministic.
#include <chrono>
#include <condition_variable>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "artvs/core/error.h"
#include "artvs/live/live_servo.h"
#include "common/random_texture.h"

using namespace artvs;

namespace {

constexpr double kPeriod = 1.0 / 15;
const cv::Size kSize(400, 300);

// Frame k of a scene sliding by (3, -2) px per frame, BGR.
cv::Mat frameImage(int k) {
  static const cv::Mat scene = artvs::testing::randomTexture(kSize, 11);
  const cv::Mat m = (cv::Mat_<double>(2, 3) << 1, 0, 3.0 * k, 0, 1, -2.0 * k);
  cv::Mat grey, bgr;
  cv::warpAffine(scene, grey, m, scene.size(), cv::INTER_CUBIC, cv::BORDER_REFLECT);
  cv::cvtColor(grey, bgr, cv::COLOR_GRAY2BGR);
  return bgr;
}

// Twelve points as they are on frame k (their goal points fixed); `tile` numbers them.
Correspondences pointsOnFrame(int k) {
  Correspondences c;
  for (int i = 0; i < 12; ++i) {
    Correspondence m;
    m.current = {90.0 + 20.0 * i + 3.0 * k, 110.0 + 15.0 * (i % 4) - 2.0 * k};
    m.desired = {80.0 + 20.0 * i, 100.0 + 15.0 * (i % 4)};
    m.tile = i;
    c.push_back(m);
  }
  return c;
}

// A method whose match() waits until the test releases it, then answers with the points of the frame it was given
// (found by comparing its image with the scene's frames), or throws.
class GatedMethod : public ServoMethod {
 public:
  struct Shared {
    std::mutex mutex;
    std::condition_variable cv;
    int released = 0, calls = 0;
    std::vector<int> seen;  // the frame index each computation was given
    bool fail = false;
  };
  explicit GatedMethod(std::shared_ptr<Shared> s) : s_(std::move(s)) {}
  std::string name() const override { return "gated"; }
  void setDesired(const Frame&, uint64_t) override {}
  MethodStep match(const Frame& current) override {
    int k = -1;
    for (int j = 0; j < 40 && k < 0; ++j)
      if (cv::norm(current.image, frameImage(j), cv::NORM_INF) == 0) k = j;
    std::unique_lock lock(s_->mutex);
    const int call = s_->calls++;
    s_->seen.push_back(k);
    s_->cv.wait(lock, [&] { return s_->released > call; });
    if (s_->fail) throw std::runtime_error("gated failure");
    MethodStep step;
    step.matches = pointsOnFrame(k);
    step.candidates = static_cast<int>(step.matches.size());
    return step;
  }

 private:
  std::shared_ptr<Shared> s_;
};

LiveServoConfig multiRateConfig() {
  LiveServoConfig c;
  c.loop = LiveLoop::MultiRate;
  c.rotation_alignment = false;
  c.limits.max_linear = 0.1;
  c.limits.max_angular = 0.5;
  c.limits.ramp_in_s = 0;
  c.nominal_period = kPeriod;
  c.tracking.scale = 1.0;  // full resolution: the carried points are exact to a few hundredths of a pixel
  return c;
}

struct Rig {
  std::shared_ptr<GatedMethod::Shared> gate = std::make_shared<GatedMethod::Shared>();
  std::unique_ptr<LiveServo> servo;
  int k = 0;  // the next frame, at t = k / 15

  explicit Rig(const LiveServoConfig& c = multiRateConfig()) {
    servo = std::make_unique<LiveServo>(std::make_unique<GatedMethod>(gate), c);
    servo->setDesired(Frame(frameImage(0), cv::Mat()));
    servo->start();
    next();  // frame 0 starts the run (alignment off: a zero); servoing starts on frame 1
  }
  LiveOutput next() {
    const CameraIntrinsics camera{400, 400, 200, 150, kSize.width, kSize.height};
    const LiveOutput out =
        servo->step(Frame(frameImage(k), cv::Mat(kSize, CV_32F, cv::Scalar(0.6))), camera, k * kPeriod);
    ++k;
    return out;
  }
  // Lets computation n end, and waits (bounded) until its result is ready for the next frame.
  void release(int n) {
    {
      std::lock_guard lock(gate->mutex);
      gate->released = n;
    }
    gate->cv.notify_all();
    const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(10);
    while (servo->computing() && std::chrono::steady_clock::now() < until)
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    ASSERT_FALSE(servo->computing()) << "the worker did not end within 10 s";
  }
  // The frames the computations were given, once n of them have started (a just-launched worker may not have yet).
  std::vector<int> seen(int n) {
    std::unique_lock lock(gate->mutex);
    const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(10);
    while (gate->calls < n && std::chrono::steady_clock::now() < until) {
      lock.unlock();
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
      lock.lock();
    }
    return gate->seen;
  }
  ~Rig() {  // never leave the worker waiting: the servo's destructor waits for it
    {
      std::lock_guard lock(gate->mutex);
      gate->released = 1 << 20;
    }
    gate->cv.notify_all();
  }
};

bool withinLimits(const Twist& v) {
  return v.allFinite() && v.head<3>().cwiseAbs().maxCoeff() <= 0.1 + 1e-15 &&
         v.tail<3>().cwiseAbs().maxCoeff() <= 0.5 + 1e-15;
}

}  // namespace

TEST(LiveMultiRate, EveryFrameGetsACommandFromPointsBroughtForwardFromTheComputedFrame) {
  Rig rig;
  // Frames 1-3: the first computation (on frame 1) is in flight; no features yet, a zero with its reason.
  for (int j = 1; j <= 3; ++j) {
    const LiveOutput out = rig.next();
    EXPECT_TRUE(out.command.isZero()) << j;
    EXPECT_EQ(out.report.fault, "waiting_for_features") << j;
    EXPECT_EQ(out.report.state, LiveState::Servoing);
  }
  rig.release(1);
  // Frame 4 takes the refresh of frame 1, carried through frames 2-4, and starts the next computation on itself.
  LiveOutput out = rig.next();
  EXPECT_EQ(out.report.fault, "");
  EXPECT_TRUE(withinLimits(out.command));
  EXPECT_GT(out.command.norm(), 0);
  EXPECT_EQ(out.report.refreshes, 1);
  EXPECT_NEAR(out.report.feature_age_s, 3 * kPeriod, 1e-12);
  ASSERT_EQ(out.matches.size(), 12u);
  const Correspondences want = pointsOnFrame(4);
  for (const Correspondence& m : out.matches) {
    EXPECT_LT((m.current - want[static_cast<size_t>(m.tile)].current).norm(), 0.05) << m.tile;
    EXPECT_EQ(m.desired, want[static_cast<size_t>(m.tile)].desired);
  }
  // Frames 5-7: the second computation (on frame 4) is still in flight; the tracked set follows every frame.
  for (int j = 5; j <= 7; ++j) {
    out = rig.next();
    EXPECT_EQ(out.report.fault, "") << j;
    EXPECT_TRUE(withinLimits(out.command));
    EXPECT_NEAR(out.report.feature_age_s, (j - 1) * kPeriod, 1e-12);
    ASSERT_EQ(out.matches.size(), 12u);
    EXPECT_LT((out.matches[0].current - pointsOnFrame(j)[static_cast<size_t>(out.matches[0].tile)].current).norm(),
              0.05);
  }
  rig.release(2);
  out = rig.next();  // frame 8 takes the refresh of frame 4
  EXPECT_EQ(out.report.refreshes, 2);
  EXPECT_NEAR(out.report.feature_age_s, 4 * kPeriod, 1e-12);
  EXPECT_EQ(rig.seen(3), (std::vector<int>{1, 4, 8}));  // back to back, each on the newest frame
  EXPECT_EQ(out.report.iteration, 8);                   // the multi-rate loop counts frames
}

TEST(LiveMultiRate, StaleFeaturesGiveAZeroWithItsReason) {
  LiveServoConfig c = multiRateConfig();
  c.max_feature_age_s = 0.25;  // under four frames
  Rig rig(c);
  rig.next();  // frame 1: computation 1
  rig.release(1);
  for (int j = 2; j <= 4; ++j) EXPECT_EQ(rig.next().report.fault, "") << j;  // ages 1-3 frames; computation 2 on 2
  LiveOutput out = rig.next();                                               // frame 5: age 4 frames = 0.27 s
  EXPECT_TRUE(out.command.isZero());
  EXPECT_EQ(out.report.fault, "stale_features");
  EXPECT_EQ(out.report.state, LiveState::Servoing);  // not a stop: a fresher refresh brings usable points
  rig.release(2);
  out = rig.next();  // frame 6 takes frame 2's refresh, 4 frames old as well; computation 3 starts on frame 6
  EXPECT_EQ(out.report.fault, "stale_features");
  rig.release(3);
  out = rig.next();
  EXPECT_EQ(out.report.fault, "");
  EXPECT_NEAR(out.report.feature_age_s, kPeriod, 1e-12);
  EXPECT_TRUE(withinLimits(out.command));
}

TEST(LiveMultiRate, AMethodErrorOnTheWorkerIsAZeroWithItsReasonAndTheNextComputationStarts) {
  Rig rig;
  rig.next();  // frame 1: computation 1
  rig.gate->fail = true;
  rig.release(1);
  LiveOutput out = rig.next();
  EXPECT_TRUE(out.command.isZero());
  EXPECT_EQ(out.report.fault, "method_error: gated failure");
  rig.gate->fail = false;
  out = rig.next();  // frame 3: a new computation starts on it
  EXPECT_EQ(out.report.fault, "waiting_for_features");
  rig.release(2);
  out = rig.next();
  EXPECT_EQ(out.report.fault, "");
  EXPECT_TRUE(withinLimits(out.command));
  EXPECT_EQ(rig.seen(3), (std::vector<int>{1, 3, 4}));
}

TEST(LiveMultiRate, ARunRestartedWhileTheMethodComputesDropsTheOldResult) {
  Rig rig;
  rig.next();  // frame 1: computation 1, in flight
  rig.servo->stop("operator");
  EXPECT_TRUE(rig.next().command.isZero());
  rig.servo->start();
  // The new run waits for the old computation before it touches the method; release it from another thread.
  std::thread releaser([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    {
      std::lock_guard lock(rig.gate->mutex);
      rig.gate->released = 1;
    }
    rig.gate->cv.notify_all();
  });
  LiveOutput out = rig.next();  // frame 3 starts the new run: it drains computation 1
  releaser.join();
  EXPECT_TRUE(out.command.isZero());
  EXPECT_EQ(out.report.refreshes, 0);
  out = rig.next();  // frame 4: computation 2 starts; computation 1's result was dropped
  EXPECT_EQ(out.report.fault, "waiting_for_features");
  out = rig.next();
  EXPECT_EQ(out.report.fault, "waiting_for_features");
  rig.release(2);
  out = rig.next();  // frame 6
  EXPECT_EQ(out.report.refreshes, 1);
  EXPECT_NEAR(out.report.feature_age_s, 2 * kPeriod, 1e-12);  // from frame 4, the new run's first
  EXPECT_TRUE(withinLimits(out.command));
}

TEST(LiveMultiRate, AStalledMethodStillEndsTheRunAtMaxIterations) {
  LiveServoConfig c = multiRateConfig();
  c.max_iterations = 4;
  Rig rig(c);  // the first computation is never released
  for (int j = 1; j <= 3; ++j) {
    const LiveOutput out = rig.next();
    EXPECT_EQ(out.report.fault, "waiting_for_features") << j;
    EXPECT_EQ(out.report.state, LiveState::Servoing) << j;
  }
  const LiveOutput out = rig.next();
  EXPECT_TRUE(out.command.isZero());
  EXPECT_EQ(out.report.state, LiveState::Stopped);
  EXPECT_EQ(out.report.stop_reason, "max_iterations");
}

TEST(LiveMultiRate, RefusesABadAgeOrTrackingScale) {
  LiveServoConfig c = multiRateConfig();
  c.max_feature_age_s = 0;
  EXPECT_THROW(LiveServo(std::make_unique<GatedMethod>(std::make_shared<GatedMethod::Shared>()), c), Error);
  c.tracking.scale = 0;
  c.max_feature_age_s = 1;
  EXPECT_THROW(LiveServo(std::make_unique<GatedMethod>(std::make_shared<GatedMethod::Shared>()), c), Error);
}
