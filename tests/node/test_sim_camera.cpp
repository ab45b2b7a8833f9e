// The simulated camera-robot without a middleware: a fake transport plays the servo node (it answers each frame
// with a state and a twist, or not at all) and records what the camera publishes.
#include <gtest/gtest.h>

#include <unistd.h>

#include <chrono>
#include <deque>
#include <filesystem>
#include <fstream>
#include <optional>
#include <thread>

#include <nlohmann/json.hpp>

#include "artvs/benchmark/sim_runner.h"
#include "artvs/core/error.h"
#include "artvs/core/geometry.h"
#include "artvs/node/sim_camera.h"

namespace artvs::node {
namespace {

using Clock = std::chrono::steady_clock;

struct SentFrame {
  ImageMessage colour, depth;
  CameraInfoMessage info;
  Pose wMc;
  std::string world_frame;
  Clock::time_point sent;
};

// The servo node's side, in this process: what it receives, what it answers (delivered inside spinFor, as a
// middleware's callback queue would deliver it).
class FakeServo final : public SimCameraTransport {
 public:
  static constexpr StampNs kStart = 1700000000123456789;  // the transport's clock at the start (it stands still)

  // Called for each frame sent (`n` counts them from 0, resends included); queues the servo's answer, if any.
  std::function<void(FakeServo&, const SentFrame&, size_t n)> answer;
  SimCamera* camera = nullptr;
  std::vector<SentFrame> frames;
  std::vector<ImageMessage> desired;
  std::vector<std::string> results, warnings;
  std::deque<std::function<void()>> inbox;
  bool deadline_first = false;
  int lose_desired = 0;  // this many desired images never reach the servo (no state answers them)

  void publishFrame(const ImageMessage& colour, const ImageMessage& depth, const CameraInfoMessage& info,
                    const Pose& world_from_camera, const std::string& world_frame) override {
    frames.push_back({colour, depth, info, world_from_camera, world_frame, Clock::now()});
    if (answer) answer(*this, frames.back(), frames.size() - 1);
  }
  void publishDesired(const ImageMessage& image) override {
    desired.push_back(image);
    if (lose_desired > 0 && lose_desired--) return;  // lost on the way, as a latched sample can be
    inbox.push_back([this] { camera->onState(R"({"has_desired": true, "state": "idle"})"); });
  }
  void publishResult(const std::string& json) override { results.push_back(json); }
  bool servoSubscribed() override { return true; }
  bool spinFor(double seconds, const std::function<bool()>& done) override {
    const auto until = Clock::now() + std::chrono::duration<double>(seconds);
    // As the ROS transports loop: no pass over the callbacks once the time is up (0 s: none at all).
    if (deadline_first && Clock::now() >= until) return done();
    for (;;) {
      while (!inbox.empty()) {
        const auto message = inbox.front();
        inbox.pop_front();
        message();
      }
      if (done()) return true;
      if (Clock::now() >= until) return false;
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
  }
  bool ok() override { return frames.size() < 100; }  // a test that never ends is stopped here ("interrupted")
  StampNs now() override { return kStart; }
  void log(LogLevel level, const std::string& text) override {
    if (level != LogLevel::Info) warnings.push_back(text);
  }

  // What a servo node sends for one frame: its state, then the twist stamped with the frame.
  void reply(StampNs stamp, nlohmann::json state, std::optional<Twist> twist) {
    state["stamp_ns"] = stamp;
    state["has_desired"] = true;
    if (!state.contains("state")) state["state"] = "servoing";
    inbox.push_back([this, s = state.dump()] { camera->onState(s); });
    if (!twist) return;
    TwistMessage t;
    t.header = {stamp, "camera_color_optical_frame"};
    t.twist = *twist;
    inbox.push_back([this, t] { camera->onTwist(t); });
  }
};

// Runs one trial to its end; the published result record.
nlohmann::json runTrial(FakeServo& servo, const nlohmann::json& params) {
  SimCamera camera(jsonParams(params), servo);
  servo.camera = &camera;
  EXPECT_EQ(camera.run(), 0);
  EXPECT_EQ(servo.results.size(), 1u);
  return servo.results.empty() ? nlohmann::json() : nlohmann::json::parse(servo.results.back());
}

CameraIntrinsics quarterCamera() {
  CameraIntrinsics k = simulationCamera();
  k.fx *= 0.25, k.fy *= 0.25, k.cx *= 0.25, k.cy *= 0.25;
  k.width /= 4, k.height /= 4;  // 1440 x 1080 -> 360 x 270
  return k;
}

// The benchmark's trials at a quarter of the resolution: the poses and the renderer the camera must use.
const SimTrials& trials() {
  static const SimTrials t(simRunConfigFrom({{"method", "oracle"}}), quarterCamera());
  return t;
}

void expectSamePose(const Pose& got, const Pose& expected, double tolerance = 1e-12) {
  EXPECT_LE((got.matrix() - expected.matrix()).cwiseAbs().maxCoeff(), tolerance) << got.matrix() << "\n---\n"
                                                                                 << expected.matrix();
}

cv::Mat pixels(const ImageMessage& m, int type) {
  return cv::Mat(static_cast<int>(m.height), static_cast<int>(m.width), type, const_cast<uint8_t*>(m.data), m.step);
}

StampNs step(double seconds) { return static_cast<StampNs>(std::llround(seconds * 1e9)); }

// Lock-step: each answered frame moves the camera by exactly the twist integrated over one clock step (fixed: 1/15
// s), the next frame is stamped one step later, and the frames are the scene rendered from the camera pose.
TEST(SimCamera, LockStepMovesByTheTwistIntegratedOverTheClockStep) {
  Twist v;
  v << 0.01, -0.02, 0.015, 0.03, -0.02, 0.05;
  FakeServo servo;
  int iteration = 0;
  servo.answer = [&](FakeServo& s, const SentFrame& f, size_t) {
    s.reply(f.colour.header.stamp_ns, {{"iteration", ++iteration}}, v);
  };
  const nlohmann::json r = runTrial(servo, {{"scale", 0.25}, {"index", 2}, {"max_frames", 6}});
  ASSERT_EQ(servo.frames.size(), 6u);
  ASSERT_EQ(servo.desired.size(), 1u);
  EXPECT_EQ(servo.desired[0].encoding, "bgr8");
  EXPECT_EQ(servo.desired[0].width, 360u);

  const CameraIntrinsics k = quarterCamera();
  const SimTrials::Setup setup = trials().setup(2);
  const Pose initial = setup.initial_wMc;
  const auto& renderer = setup.renderer;
  Pose expected = initial;
  for (size_t i = 0; i < servo.frames.size(); ++i) {
    SCOPED_TRACE("frame " + std::to_string(i));
    const SentFrame& f = servo.frames[i];
    expectSamePose(f.wMc, expected);
    EXPECT_EQ(f.world_frame, "world");
    EXPECT_EQ(f.colour.header.frame_id, "camera_color_optical_frame");
    // Stamps: the transport's clock at the start plus the simulated time, to the nanosecond.
    EXPECT_NEAR(static_cast<double>(f.colour.header.stamp_ns - FakeServo::kStart),
                static_cast<double>(step(static_cast<double>(i) / 15)), 1.0);
    EXPECT_EQ(f.depth.header.stamp_ns, f.colour.header.stamp_ns);
    EXPECT_EQ(f.info.header.stamp_ns, f.colour.header.stamp_ns);
    EXPECT_EQ(f.colour.encoding, "bgr8");
    EXPECT_EQ(f.depth.encoding, "32FC1");
    EXPECT_EQ(f.colour.width, 360u);
    EXPECT_EQ(f.colour.height, 270u);
    EXPECT_EQ(f.colour.step, 360u * 3);
    EXPECT_EQ(f.info.width, 360u);
    EXPECT_EQ(f.info.height, 270u);
    EXPECT_DOUBLE_EQ(f.info.k[0], k.fx);
    EXPECT_DOUBLE_EQ(f.info.k[2], k.cx);
    EXPECT_DOUBLE_EQ(f.info.k[4], k.fy);
    EXPECT_DOUBLE_EQ(f.info.k[5], k.cy);
    EXPECT_DOUBLE_EQ(f.info.k[8], 1.0);
    // The pixels are the trial's renderer at that pose.
    const RenderedFrame view = renderer->render(expected);
    EXPECT_EQ(cv::norm(pixels(f.colour, CV_8UC3), view.image, cv::NORM_INF), 0.0);
    cv::Mat depth = pixels(f.depth, CV_32FC1).clone(), want = view.depth.clone();
    EXPECT_EQ(cv::countNonZero(depth == depth), cv::countNonZero(want == want)) << "the same pixels miss the ground";
    cv::patchNaNs(depth, 0), cv::patchNaNs(want, 0);
    EXPECT_EQ(cv::norm(depth, want, cv::NORM_INF), 0.0);
    expected = integrateBodyTwist(expected, v, 1.0 / 15);
  }
  // integrateBodyTwist is the body-frame update wMc exp(v dt):
  expectSamePose(servo.frames[0].wMc * expSE3(v / 15), servo.frames[1].wMc, 1e-12);

  const Pose& goal = trials().desiredPose();
  EXPECT_EQ(r["stop_reason"], "max_frames");
  EXPECT_EQ(r["mode"], "lockstep");
  EXPECT_EQ(r["clock"], "fixed");
  EXPECT_EQ(r["index"], 2);
  EXPECT_EQ(r["frames"], 6);
  EXPECT_EQ(r["iterations"], 6);
  EXPECT_NEAR(r["et0_cm"].get<double>(), translationErrorCm(initial, goal), 1e-9);
  EXPECT_NEAR(r["er0_deg"].get<double>(), rotationErrorDeg(initial, goal), 1e-9);
  // The last twist is integrated too: the record judges the pose after it.
  EXPECT_NEAR(r["et_cm"].get<double>(), translationErrorCm(expected, goal), 1e-9);
  EXPECT_NEAR(r["er_deg"].get<double>(), rotationErrorDeg(expected, goal), 1e-9);
  EXPECT_GT(translationErrorCm(expected, initial), 0.5) << "the camera moved";
  EXPECT_GT(std::abs(r["et_cm"].get<double>() - r["et0_cm"].get<double>()), 0.01) << "the record judges the moved pose";
  EXPECT_TRUE(servo.warnings.empty());
}

// A frame without answer is sent again, unchanged, after ~resend_after; the copy does not count as a frame.
TEST(SimCamera, UnansweredFrameIsSentAgainAfterResendAfter) {
  FakeServo servo;
  servo.answer = [](FakeServo& s, const SentFrame& f, size_t n) {
    if (n != 0) s.reply(f.colour.header.stamp_ns, {{"iteration", static_cast<int>(n)}}, Twist::Zero());
  };
  const nlohmann::json r = runTrial(servo, {{"scale", 0.25}, {"max_frames", 2}, {"resend_after", 0.3}});
  ASSERT_EQ(servo.frames.size(), 3u);
  const SentFrame &first = servo.frames[0], &again = servo.frames[1], &next = servo.frames[2];
  EXPECT_EQ(again.colour.header.stamp_ns, first.colour.header.stamp_ns);
  expectSamePose(again.wMc, first.wMc, 0);
  EXPECT_EQ(next.colour.header.stamp_ns - first.colour.header.stamp_ns, step(1.0 / 15));
  const double waited = std::chrono::duration<double>(again.sent - first.sent).count();
  EXPECT_GE(waited, 0.3);
  EXPECT_LT(waited, 0.3 + 0.25);
  const double answered = std::chrono::duration<double>(next.sent - again.sent).count();
  EXPECT_LT(answered, 0.25) << "an answered frame is followed at once";
  EXPECT_EQ(r["frames"], 2);
  EXPECT_EQ(r["stop_reason"], "max_frames");
}

// A desired image the servo never got is sent again after ~resend_after, the same image, until a state says the
// servo holds one; only then does the first frame leave.
TEST(SimCamera, LostDesiredImageIsSentAgainUntilTheServoHoldsOne) {
  FakeServo servo;
  servo.lose_desired = 2;
  servo.answer = [](FakeServo& s, const SentFrame& f, size_t n) {
    s.reply(f.colour.header.stamp_ns, {{"iteration", static_cast<int>(n) + 1}}, Twist::Zero());
  };
  const auto started = Clock::now();
  const nlohmann::json r = runTrial(servo, {{"scale", 0.25}, {"max_frames", 1}, {"resend_after", 0.1}});
  ASSERT_EQ(servo.desired.size(), 3u);
  for (const ImageMessage& d : servo.desired) {
    EXPECT_EQ(d.header.stamp_ns, servo.desired[0].header.stamp_ns);
    EXPECT_EQ(d.data, servo.desired[0].data);  // the kept message itself
    EXPECT_EQ(d.size, servo.desired[0].size);
  }
  ASSERT_EQ(servo.frames.size(), 1u);
  EXPECT_GE(std::chrono::duration<double>(servo.frames[0].sent - started).count(), 0.2);
  EXPECT_TRUE(servo.warnings.empty()) << servo.warnings.front();
  EXPECT_EQ(r["frames"], 1);
}

// No answer at all: resent until ~start_timeout, then the trial ends as servo_timeout, not converged.
TEST(SimCamera, SilentServoEndsAsServoTimeout) {
  FakeServo servo;
  const nlohmann::json r = runTrial(servo, {{"scale", 0.25}, {"resend_after", 0.1}, {"start_timeout", 0.35}});
  ASSERT_GE(servo.frames.size(), 3u);
  EXPECT_LE(servo.frames.size(), 5u);
  for (const SentFrame& f : servo.frames) EXPECT_EQ(f.colour.header.stamp_ns, FakeServo::kStart);
  EXPECT_EQ(r["stop_reason"], "servo_timeout");
  EXPECT_EQ(r["converged"], false);
  EXPECT_EQ(r["frames"], 1);
}

// The servo's own end (state converged) ends the trial with the servo's stop reason; the record has every field,
// and ~result holds the same record. The preset's clock sets the step (fps:30).
TEST(SimCamera, ConvergedStateEndsTheTrialWithItsStopReason) {
  const std::string path =
      (std::filesystem::temp_directory_path() / ("sim_camera_result_" + std::to_string(::getpid()) + ".json")).string();
  FakeServo servo;
  servo.answer = [](FakeServo& s, const SentFrame& f, size_t n) {
    if (n == 1) s.inbox.push_back([&s] { s.camera->onState("{not json"); });  // skipped with a warning
    nlohmann::json state = {{"iteration", static_cast<int>(n) + 1}};
    if (n == 4) state.update({{"state", "converged"}, {"stop_reason", "mean_px_below_threshold"}});
    s.reply(f.colour.header.stamp_ns, state, Twist::Zero());
  };
  const nlohmann::json r = runTrial(servo, {{"scale", 0.25},
                                            {"index", 3},
                                            {"clock", "fps:30"},
                                            {"result", path},
                                            {"world_frame", "map"},
                                            {"frame_id", "cam"}});
  ASSERT_EQ(servo.frames.size(), 5u);
  EXPECT_EQ(servo.frames[1].colour.header.stamp_ns - servo.frames[0].colour.header.stamp_ns, step(1.0 / 30));
  EXPECT_EQ(servo.frames[4].world_frame, "map");
  EXPECT_EQ(servo.frames[4].colour.header.frame_id, "cam");
  EXPECT_EQ(servo.desired[0].header.frame_id, "cam");
  EXPECT_EQ(servo.desired[0].header.stamp_ns, FakeServo::kStart);
  ASSERT_EQ(servo.warnings.size(), 1u);
  EXPECT_EQ(servo.warnings[0], "unreadable servo state");

  const Pose initial = trials().setup(3).initial_wMc;
  const Pose& goal = trials().desiredPose();
  const double et0 = translationErrorCm(initial, goal), er0 = rotationErrorDeg(initial, goal);
  EXPECT_EQ(r["stop_reason"], "mean_px_below_threshold");
  EXPECT_EQ(r["index"], 3);
  EXPECT_EQ(r["mode"], "lockstep");
  EXPECT_EQ(r["clock"], "fps:30");
  EXPECT_EQ(r["perturbed"], false);
  EXPECT_EQ(r["iterations"], 5);
  EXPECT_EQ(r["frames"], 5);
  EXPECT_NEAR(r["et0_cm"].get<double>(), et0, 1e-9);
  EXPECT_NEAR(r["er0_deg"].get<double>(), er0, 1e-9);
  EXPECT_NEAR(r["et_cm"].get<double>(), et0, 1e-9) << "zero twists: the camera did not move";
  EXPECT_NEAR(r["er_deg"].get<double>(), er0, 1e-9);
  EXPECT_EQ(r["converged"], judgeConverged(et0, er0, et0, er0));
  EXPECT_EQ(r["rotation_deg"], -1);
  EXPECT_EQ(r["ideal_rotation_deg"], idealRotationDeg(initial, goal));
  EXPECT_EQ(r["gripper_closed"], false);
  EXPECT_EQ(r["grasp_done"], false);
  EXPECT_EQ(r["depth_at_close_m"], -1.0);
  const SentFrame& last = servo.frames.back();
  EXPECT_EQ(r["final_depth_m"].get<double>(), pixels(last.depth, CV_32FC1).at<float>(135, 180));
  EXPECT_GE(r["wall_s"].get<double>(), 0.0);
  EXPECT_LT(r["wall_s"].get<double>(), 30.0);
  EXPECT_EQ(r.size(), 19u) << r.dump();

  std::ifstream f(path);
  ASSERT_TRUE(f) << "no ~result file";
  std::string line;
  std::getline(f, line);
  EXPECT_EQ(line, servo.results.back());
  std::filesystem::remove(path);
}

// The alignment answer (alignment_roll instead of a twist): with ~instant_alignment the camera rolls by it at once,
// the next frame follows one 1/15 s step later, and the record names the servo's angle.
TEST(SimCamera, AlignmentRollIsAppliedInstantlyAndRecorded) {
  FakeServo servo;
  const double roll = -M_PI / 2;  // the servo node rolls by -a: a = 90 deg
  servo.answer = [&](FakeServo& s, const SentFrame& f, size_t n) {
    if (n == 0) s.inbox.push_back([&s, roll] { s.camera->onRoll(roll); });
    else s.reply(f.colour.header.stamp_ns, {{"iteration", 1}}, Twist::Zero());
  };
  const nlohmann::json r = runTrial(servo, {{"scale", 0.25}, {"max_frames", 2}, {"instant_alignment", true}});
  ASSERT_EQ(servo.frames.size(), 2u);
  expectSamePose(servo.frames[1].wMc, rollAboutOpticalAxis(servo.frames[0].wMc, roll));
  EXPECT_EQ(servo.frames[1].colour.header.stamp_ns - servo.frames[0].colour.header.stamp_ns, step(1.0 / 15));
  EXPECT_EQ(r["rotation_deg"], 90.0);
  const Pose& goal = trials().desiredPose();
  EXPECT_NEAR(r["er_deg"].get<double>(), rotationErrorDeg(servo.frames[1].wMc, goal), 1e-9);
  EXPECT_NEAR(r["et_cm"].get<double>(), r["et0_cm"].get<double>(), 1e-9) << "a roll about the optical axis";
}

// Start poses: ~offset_from_desired [dx, dy, dz] from the goal, or ~pose [x, y, z, qx, qy, qz, qw].
TEST(SimCamera, StartPoseParameters) {
  const Pose& goal = trials().desiredPose();
  {
    FakeServo servo;
    servo.answer = [](FakeServo& s, const SentFrame& f, size_t) {
      s.reply(f.colour.header.stamp_ns, {}, Twist::Zero());
    };
    runTrial(servo, {{"scale", 0.25}, {"max_frames", 1}, {"offset_from_desired", {0.02, -0.01, -0.02}}});
    ASSERT_EQ(servo.frames.size(), 1u);
    expectSamePose(servo.frames[0].wMc, goal * Eigen::Translation3d(0.02, -0.01, -0.02));
  }
  {
    const Eigen::Quaterniond q(Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized()));
    FakeServo servo;
    servo.answer = [](FakeServo& s, const SentFrame& f, size_t) {
      s.reply(f.colour.header.stamp_ns, {}, Twist::Zero());
    };
    runTrial(servo, {{"scale", 0.25}, {"max_frames", 1}, {"pose", {0.1, -0.2, 0.7, q.x(), q.y(), q.z(), q.w()}}});
    ASSERT_EQ(servo.frames.size(), 1u);
    expectSamePose(servo.frames[0].wMc, Eigen::Translation3d(0.1, -0.2, 0.7) * q, 1e-12);
  }
}

// Free-running: frames on the wall clock at ~rate, the latest twist integrated over the elapsed wall time; depth in
// millimetres with ~depth_encoding 16UC1; the gripper's close records the centre depth.
TEST(SimCamera, FreeRunningIntegratesTheLatestTwistOverWallTime) {
  Twist v;
  v << 0.02, 0.01, -0.03, 0.02, 0.01, -0.04;
  FakeServo servo;
  servo.answer = [&](FakeServo& s, const SentFrame& f, size_t n) {
    s.reply(f.colour.header.stamp_ns, {{"iteration", static_cast<int>(n)}}, v);
    if (n == 2) s.inbox.push_back([&s] { s.camera->onGripper(); });
  };
  const nlohmann::json r = runTrial(servo, {{"scale", 0.25},
                                            {"mode", "free"},
                                            {"rate", 30.0},
                                            {"judge", false},
                                            {"max_frames", 5},
                                            {"command_timeout", 5.0},
                                            {"depth_encoding", "16UC1"}});
  ASSERT_EQ(servo.frames.size(), 5u);
  EXPECT_EQ(r["mode"], "free");
  EXPECT_EQ(r["stop_reason"], "max_frames");
  EXPECT_EQ(r["frames"], 5);
  const double period = std::chrono::duration<double>(servo.frames[4].sent - servo.frames[0].sent).count() / 4;
  EXPECT_GT(period, 1.0 / 30 - 0.005);
  EXPECT_LT(period, 1.0 / 30 + 0.05) << "frames late on the wall clock";
  expectSamePose(servo.frames[0].wMc, trials().setup(0).initial_wMc);
  for (size_t i = 1; i < servo.frames.size(); ++i) {
    SCOPED_TRACE("frame " + std::to_string(i));
    // Body-frame motion between two frames: exactly v times the wall time between them.
    const Twist moved = logSE3(servo.frames[i - 1].wMc.inverse() * servo.frames[i].wMc);
    const double dt = moved[0] / v[0];
    EXPECT_GT(dt, 0.005);
    EXPECT_LT(dt, 0.2);
    EXPECT_LT((moved - v * dt).cwiseAbs().maxCoeff(), 1e-9) << moved.transpose();
  }
  const SentFrame& closed = servo.frames[2];
  ASSERT_EQ(closed.depth.encoding, "16UC1");
  const RenderedFrame view = trials().setup(0).renderer->render(closed.wMc);
  cv::Mat finite = view.depth.clone(), mm;
  cv::patchNaNs(finite, 0);
  finite.convertTo(mm, CV_16U, 1000.0);
  EXPECT_EQ(cv::norm(pixels(closed.depth, CV_16UC1), mm, cv::NORM_INF), 0.0);
  EXPECT_EQ(r["gripper_closed"], true);
  EXPECT_NEAR(r["depth_at_close_m"].get<double>(), view.depth.at<float>(135, 180), 1e-6);
}

// Free-running: a twist moves the camera from its arrival, not from the frame it answers (the servo's latency is
// part of the loop, as on a robot): the previous twist runs until the next one arrives. Pure translations along x
// and y commute, so the two shares of a frame interval read off the motion.
TEST(SimCamera, FreeRunningExecutesEachTwistFromItsArrival) {
  Twist v = Twist::Zero(), w = Twist::Zero();
  v[0] = 0.02;
  w[1] = 0.03;
  FakeServo servo;
  servo.answer = [&](FakeServo& s, const SentFrame& f, size_t n) {
    if (n == 0) s.reply(f.colour.header.stamp_ns, {}, v);
    if (n != 1) return;
    s.inbox.push_back([] { std::this_thread::sleep_for(std::chrono::milliseconds(50)); });  // the servo computes
    s.reply(f.colour.header.stamp_ns, {}, w);
  };
  runTrial(servo, {{"scale", 0.25},
                   {"mode", "free"},
                   {"rate", 5.0},
                   {"judge", false},
                   {"max_frames", 3},
                   {"command_timeout", 5.0}});
  ASSERT_EQ(servo.frames.size(), 3u);
  const Twist first = logSE3(servo.frames[0].wMc.inverse() * servo.frames[1].wMc);
  EXPECT_LT(first.tail<5>().cwiseAbs().maxCoeff(), 1e-12) << first.transpose();
  const Twist second = logSE3(servo.frames[1].wMc.inverse() * servo.frames[2].wMc);
  const double v_s = second[0] / v[0], w_s = second[1] / w[1];
  EXPECT_GE(v_s, 0.045) << "the old twist ran until the new one arrived";
  EXPECT_GT(w_s, 0.05) << "then the new one ran";
  const double interval = std::chrono::duration<double>(servo.frames[2].sent - servo.frames[1].sent).count();
  EXPECT_NEAR(v_s + w_s, interval, 0.02);
  EXPECT_LT(second.tail<4>().cwiseAbs().maxCoeff(), 1e-12) << second.transpose();
}

// Free-running: a twist runs for ~command_timeout after its arrival and then the robot stops, whatever the frame
// clock: a servo slower than the timeout moves the camera in steps, never by a stale command.
TEST(SimCamera, FreeRunningTwistExpiresAfterTheCommandTimeout) {
  Twist v;
  v << 0.02, 0.01, -0.03, 0.02, 0.01, -0.04;
  FakeServo servo;
  servo.answer = [&](FakeServo& s, const SentFrame& f, size_t n) {
    s.reply(f.colour.header.stamp_ns, {}, n == 0 ? std::optional<Twist>(v) : std::nullopt);  // then states only
  };
  runTrial(servo, {{"scale", 0.25},
                   {"mode", "free"},
                   {"rate", 5.0},
                   {"judge", false},
                   {"max_frames", 3},
                   {"command_timeout", 0.05}});
  ASSERT_EQ(servo.frames.size(), 3u);
  const Twist moved = logSE3(servo.frames[0].wMc.inverse() * servo.frames[1].wMc);
  EXPECT_LT((moved - v * 0.05).cwiseAbs().maxCoeff(), 1e-9) << moved.transpose();
  expectSamePose(servo.frames[2].wMc, servo.frames[1].wMc);
}

// Free-running behind schedule (frames asked faster than they render, as on a loaded machine): the camera still
// reads the servo's twists and states between frames, moves, and ends the trial when the servo says so.
TEST(SimCamera, FreeRunningBehindItsRateStillReadsTheServo) {
  Twist v = Twist::Zero();
  v[2] = 0.05;
  FakeServo servo;
  servo.deadline_first = true;
  servo.answer = [&](FakeServo& s, const SentFrame& f, size_t n) {
    nlohmann::json state = {{"iteration", static_cast<int>(n) + 1}};
    if (n == 5) state.update({{"state", "converged"}, {"stop_reason", "converged_pixels"}});
    s.reply(f.colour.header.stamp_ns, state, v);
  };
  const nlohmann::json r = runTrial(servo, {{"scale", 0.25}, {"mode", "free"}, {"rate", 1000.0}});
  EXPECT_EQ(r["stop_reason"], "converged_pixels") << r.dump();
  EXPECT_LE(servo.frames.size(), 8u);
  const Twist moved = logSE3(servo.frames.front().wMc.inverse() * servo.frames.back().wMc);
  EXPECT_GT(moved[2], 0.0) << "the camera executed the twists";
}

// Parameters the node cannot run with: Error, before anything is published where the check allows it.
TEST(SimCamera, BadParametersAreRefused) {
  const auto refused = [](const nlohmann::json& params, const std::string& words) {
    FakeServo servo;
    try {
      SimCamera camera(jsonParams(params), servo);
      ADD_FAILURE() << "accepted " << params.dump();
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
    }
  };
  refused({{"mode", "bogus"}}, "~mode must be lockstep or free");
  refused({{"clock", "camera:15"}}, "~clock camera is artvs sim's");
  refused({{"scale", 0}}, "~scale in (0, 4]");
  refused({{"scale", 5}}, "~scale in (0, 4]");
  refused({{"rate", 0}}, "~rate must be > 0");
  refused({{"mode", 3}}, "~mode must be a string");
  refused({{"max_frames", 2.5}}, "~max_frames must be an integer");
  refused({{"scale", 0.25}, {"pose", {0, 0, 1, 0, 0, 0}}}, "~pose must be [x, y, z, qx, qy, qz, qw]");
  refused({{"scale", 0.25}, {"pose", {0, 0, 1, 0, 0, 0, 2}}}, "~pose quaternion is not unit");
  refused({{"scale", 0.25}, {"offset_from_desired", {0.1, 0.2}}}, "~offset_from_desired must be [dx, dy, dz]");
  refused({{"scale", 0.25}, {"offset_from_desired", "near"}}, "~offset_from_desired must be a list of numbers");
}

}  // namespace
}  // namespace artvs::node
