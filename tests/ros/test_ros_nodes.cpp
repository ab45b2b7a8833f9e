// The ROS 1 layer against the real middleware: a private rosmaster per test (tests run one per process under
// ctest), the nodes as child processes, this process as the robot, the camera or the observer.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <map>
#include <mutex>
#include <optional>
#include <sstream>

#include <geometry_msgs/TransformStamped.h>
#include <geometry_msgs/Twist.h>
#include <geometry_msgs/TwistStamped.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <std_msgs/Float64.h>
#include <std_msgs/String.h>
#include <std_srvs/Trigger.h>
#include <tf2_ros/static_transform_broadcaster.h>
#include <nlohmann/json.hpp>

#include "artvs/benchmark/sim_runner.h"
#include "artvs/benchmark/sim_settings.h"
#include "artvs/core/geometry.h"
#include "ros_harness.h"
#include "ros_io.h"
#include "trial_record.h"

namespace artvs {
namespace {

using testing::ChildProcess;
using testing::expectEndsLike;
using testing::RosWorld;
using testing::waitFor;

// Messages of one topic as they arrive (the spinner's threads write, the test reads).
template <class M>
class Inbox {
 public:
  Inbox(ros::NodeHandle& nh, const std::string& topic) {
    sub_ = nh.subscribe<M>(topic, 100, [this](const typename M::ConstPtr& m) {
      std::lock_guard<std::mutex> lock(mutex_);
      all_.push_back(*m);
      arrivals_.push_back(std::chrono::steady_clock::now());
    });
  }
  std::vector<M> all() {
    std::lock_guard<std::mutex> lock(mutex_);
    return all_;
  }
  M last() {  // a default message when none arrived yet
    std::lock_guard<std::mutex> lock(mutex_);
    return all_.empty() ? M() : all_.back();
  }
  size_t size() {
    std::lock_guard<std::mutex> lock(mutex_);
    return all_.size();
  }
  std::vector<std::chrono::steady_clock::time_point> arrivals() {
    std::lock_guard<std::mutex> lock(mutex_);
    return arrivals_;
  }
  // The publisher is connected: a message it sends from now on reaches this inbox.
  bool connected() const { return sub_.getNumPublishers() > 0; }
  void clear() {
    std::lock_guard<std::mutex> lock(mutex_);
    all_.clear();
    arrivals_.clear();
  }

 private:
  ros::Subscriber sub_;
  std::mutex mutex_;
  std::vector<M> all_;
  std::vector<std::chrono::steady_clock::time_point> arrivals_;
};

nlohmann::json parse(const std_msgs::String& s) { return nlohmann::json::parse(s.data); }

bool isZero(const geometry_msgs::TwistStamped& t) { return ros_io::twistOf(t.twist).cwiseAbs().maxCoeff() == 0.0; }

std::string binary(const std::string& name) { return std::string(ARTVS_BINARY_DIR) + "/bin/" + name; }

void requireRos() {
  if (!std::filesystem::exists("/usr/bin/rosmaster")) {
    if (const char* ci = std::getenv("CI"); ci && std::string(ci) == "true")
      FAIL() << "rosmaster missing (scripts/install-deps.sh installs python3-rosmaster)";
    GTEST_SKIP() << "SKIPPED: /usr/bin/rosmaster is not installed (scripts/install-deps.sh installs it)";
  }
}

const std::vector<std::string> kSimRemaps = {"cmd_vel:=/artvs_servo_node/cmd_vel",
                                             "alignment_roll:=/artvs_servo_node/alignment_roll",
                                             "servo_state:=/artvs_servo_node/state"};

std::vector<std::string> concat(std::vector<std::string> a, const std::vector<std::string>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

nlohmann::json readResult(const std::string& path) {
  std::ifstream f(path);
  if (!f) return nullptr;
  return nlohmann::json::parse(f);
}

// A lock-step trial over ROS; the sim camera node's result record.
nlohmann::json runOverRos(RosWorld& world, const std::vector<std::string>& servo_args,
                          const std::vector<std::string>& sim_args, double timeout_s,
                          const std::string& name = "result") {
  const std::string result = world.dir() + "/" + name + ".json";
  ChildProcess& servo = world.start("artvs_servo_node", concat({"_autostart:=true"}, servo_args));
  ChildProcess& sim =
      world.start("artvs_sim_camera_node", concat(concat({"_result:=" + result}, sim_args), kSimRemaps));
  const int rc = sim.wait(timeout_s);
  servo.stop();
  EXPECT_EQ(rc, 0) << "sim camera node did not end in time; logs in " << world.dir();
  return readResult(result);
}

// (a) Lock-step over ROS ends like `artvs sim` on the same pose and clock (fixed, dt = 1/15 s): the alignment roll
// applied instantly as the simulator does, no ramp-in and the simulator's per-component clip as the only limit.
// The node's desired image comes without depth, so its default alignment (fine-1024-rectified on the built-in
// backbone) cannot rectify: both sides name the same alignment without the rectification.
void expectSameAsArtvsSim(const std::string& method, const std::vector<int>& poses) {
  RosWorld world("lockstep_" + method);  // one master per test process (ros::init runs once per process)
  for (const int index : poses) {
    SimRunConfig config =
        simRunConfigFrom({{"method", method}, {"index", std::to_string(index)}, {"alignment", "fine-1024-rescored"}});
    const TrialResult expected = SimTrials(config).run(index);
    const nlohmann::json got = runOverRos(
        world,
        {"_method:=" + method, "_index:=" + std::to_string(index), "_external_alignment:=true", "_limits/ramp_in_s:=0",
         "_limits/max_linear:=1.0", "_limits/max_angular:=1.0", "_alignment:=fine-1024-rescored"},
        {"_index:=" + std::to_string(index), "_instant_alignment:=true"}, 600, "pose" + std::to_string(index));
    ASSERT_FALSE(got.is_null()) << "no result record in " << world.dir();
    SCOPED_TRACE(method + " pose " + std::to_string(index) + ": " + got.dump());
    expectEndsLike(got, expected);
  }
}

// A command-line tool of ROS 1's (roslaunch, rosservice, rostopic): skipped where it is not installed, failed in CI.
void requireTool(const std::string& path) {
  if (!std::filesystem::exists(path)) {
    if (const char* ci = std::getenv("CI"); ci && std::string(ci) == "true")
      FAIL() << path << " missing (scripts/install-deps.sh installs it)";
    GTEST_SKIP() << "SKIPPED: " << path << " is not installed (scripts/install-deps.sh installs it)";
  }
}

std::string slurp(const std::string& path) {
  std::ifstream f(path);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

// docs/ros.md's quick-start loop as typed: `roslaunch artvs sim_loop.launch method:=orb index:=5` with build/ros on
// ROS_PACKAGE_PATH ends like `artvs sim --index 5 --method orb`. The record is read from the camera node's latched
// ~trial_result, so the command needs no argument of the test's.
TEST(RosSlow, ReadmeSimLoopLaunchEndsLikeArtvsSim) {
  requireRos();
  requireTool("/usr/bin/roslaunch");
  RosWorld world("readme_launch");
  Inbox<std_msgs::String> results(world.nh(), "/artvs_sim_camera_node/trial_result");
  const TrialResult expected = SimTrials(simRunConfigFrom({{"method", "orb"}, {"index", "5"}})).run(5);
  setenv("ROS_PACKAGE_PATH", (std::string(ARTVS_BINARY_DIR) + "/ros").c_str(), 1);
  // roslaunch uses the world's master (ROS_MASTER_URI); the camera node is required, so the launch ends with it.
  ChildProcess& launch = world.start("/usr/bin/roslaunch", {"artvs", "sim_loop.launch", "method:=orb", "index:=5"});
  ASSERT_TRUE(waitFor(600, [&] { return results.size() > 0; })) << "no trial result; logs in " << world.dir();
  EXPECT_EQ(launch.wait(60), 0) << "roslaunch did not end with its required node; log in " << world.dir();
  const nlohmann::json got = parse(results.last());
  SCOPED_TRACE(got.dump());
  EXPECT_EQ(got["mode"].get<std::string>(), "lockstep");
  expectEndsLike(got, expected);
}

// docs/ros.md's quick-start commands as typed: `rosservice call /artvs_servo_node/start` (and `capture_desired`) answer
// success, and `rostopic echo -n 1 /artvs_servo_node/cmd_vel` prints the twist the running servo sends.
TEST(Ros, ReadmeServiceCallAndTopicEcho) {
  requireRos();
  requireTool("/usr/bin/rosservice");
  requireTool("/usr/bin/rostopic");
  RosWorld world("readme_cli");
  Inbox<std_msgs::String> states(world.nh(), "/artvs_servo_node/state");
  world.start("artvs_servo_node", {"_method:=orb", "_index:=0"});
  world.start("artvs_sim_camera_node",
              concat({"_index:=0", "_mode:=free", "_rate:=15", "_scale:=0.25", "_judge:=false"}, kSimRemaps));
  ASSERT_TRUE(waitFor(60,
                      [&] {
                        for (const auto& s : states.all())
                          if (parse(s)["has_desired"].get<bool>()) return true;
                        return false;
                      }))
      << "no servo node with a desired image; logs in " << world.dir();
  const auto run = [&](const std::vector<std::string>& argv, const std::string& name) {
    const std::string log = world.dir() + "/" + name + ".txt";
    ChildProcess tool(argv, log);
    EXPECT_EQ(tool.wait(60), 0) << name << ": " << slurp(log);
    return slurp(log);
  };
  const std::string started = run({"/usr/bin/rosservice", "call", "/artvs_servo_node/start"}, "start");
  EXPECT_NE(started.find("success: True"), std::string::npos) << started;
  const std::string echoed = run({"/usr/bin/rostopic", "echo", "-n", "1", "/artvs_servo_node/cmd_vel"}, "echo");
  for (const char* field : {"frame_id: \"camera_color_optical_frame\"", "linear:", "angular:", "z:"})
    EXPECT_NE(echoed.find(field), std::string::npos) << field << " not in: " << echoed;
  const std::string captured =
      run({"/usr/bin/rosservice", "call", "/artvs_servo_node/capture_desired"}, "capture_desired");
  EXPECT_NE(captured.find("success: True"), std::string::npos) << captured;
}

TEST(RosSlow, LockStepOrbEndsLikeArtvsSim) {
  requireRos();
  expectSameAsArtvsSim("orb", {0, 5});
}

TEST(RosSlow, LockStepBuiltinArtvsEndsLikeArtvsSim) {
  requireRos();
  expectSameAsArtvsSim("artvs", {0, 5});
}

// (a) Free-running: frames at 15 Hz on the wall clock, twists integrated over wall time, the default limits and
// ramp-in (ORB: built-in ART-VS's first iterations on this pose command up to 0.8 m/s, which the default 0.1 m/s
// limit slows to no convergence within minutes). Poses whose goal needs a roll of 270 (pose 0), 90 (100) and 0 deg
// (50), at half size; ORB has no alignment, so the law itself turns the camera.
void expectFreeRunningConverges(const std::vector<int>& poses, double scale) {
  RosWorld world("free");
  for (const int index : poses) {
    const std::string i = std::to_string(index);
    const nlohmann::json got =
        runOverRos(world, {"_method:=orb", "_index:=" + i},
                   {"_index:=" + i, "_mode:=free", "_rate:=15", "_scale:=" + std::to_string(scale)}, 600, "pose" + i);
    ASSERT_FALSE(got.is_null()) << "no result record in " << world.dir();
    SCOPED_TRACE("pose " + i + ": " + got.dump());
    EXPECT_TRUE(got["converged"].get<bool>());
    EXPECT_LT(got["et_cm"].get<double>(), 1.0);
    EXPECT_LT(got["er_deg"].get<double>(), 1.0);
  }
}

TEST(RosSlow, FreeRunningOrbConverges) {
  requireRos();
  expectFreeRunningConverges({0, 100, 50}, 0.5);
}

// Pose 5 (a 270 deg roll, 123 deg off the goal) at full size, as lock-step and artvs sim converge on it. At half
// size ORB's matches on this pose lead away from the goal in lock-step as well (measured: 326 iterations, 173 cm,
// diverged): the image size, not the wall clock.
TEST(RosSlow, FreeRunningOrbConvergesOnPose5AtFullSize) {
  requireRos();
  expectFreeRunningConverges({5}, 1.0);
}

// The alignment roll on a robot: commanded by the servo node as twists about the optical axis and executed by the
// (simulated) robot, it ends where artvs sim's instant roll puts the camera. Lock-step, stopped right after the roll.
TEST(Ros, CommandedAlignmentRollEndsWhereTheInstantRollWould) {
  requireRos();
  RosWorld world("roll");
  Inbox<std_msgs::String> states(world.nh(), "/artvs_servo_node/state");
  // Frame 0 aligns and starts the roll; a quarter turn at 0.3 rad/s and 15 Hz is 79 commands; frame 79 ends it.
  const nlohmann::json got = runOverRos(world, {"_method:=artvs", "_alignment:=paper", "_index:=5"},
                                        {"_index:=5", "_scale:=0.5", "_max_frames:=80"}, 120);
  ASSERT_FALSE(got.is_null());
  double rotation = -1;
  int aligning = 0;
  for (const auto& m : states.all()) {
    const nlohmann::json j = parse(m);
    rotation = std::max(rotation, j["rotation_deg"].get<double>());
    aligning += j["state"].get<std::string>() == "aligning" ? 1 : 0;
  }
  ASSERT_NEAR(rotation, got["ideal_rotation_deg"].get<int>(), 1e-6) << got.dump();
  EXPECT_EQ(aligning, 79);
  const SimTrials trials(simRunConfigFrom({{"method", "oracle"}}));
  const Pose rolled = rollAboutOpticalAxis(trials.setup(5).initial_wMc, -rotation * M_PI / 180);
  // 1e-5 deg: the roll is integrated over nanosecond frame stamps that start at the wall clock (about 1e-8 rad of
  // rounding over the 79 steps, which varies from run to run).
  EXPECT_NEAR(got["er_deg"].get<double>(), rotationErrorDeg(rolled, trials.desiredPose()), 1e-5) << got.dump();
  EXPECT_NEAR(got["et_cm"].get<double>(), got["et0_cm"].get<double>(), 1e-9) << "a roll about the optical axis";
}

// (b) The camera stops: a zero twist within the timeout, and the state says why.
TEST(Ros, WatchdogZeroesTheTwistWhenTheCameraStops) {
  requireRos();
  RosWorld world("watchdog");
  Inbox<geometry_msgs::TwistStamped> twists(world.nh(), "/artvs_servo_node/cmd_vel");
  Inbox<std_msgs::String> states(world.nh(), "/artvs_servo_node/state");
  ChildProcess& servo = world.start("artvs_servo_node", {"_method:=orb", "_autostart:=true", "_timeout:=0.5"});
  ChildProcess& sim = world.start("artvs_sim_camera_node",
                                  concat({"_index:=0", "_mode:=free", "_rate:=15", "_scale:=0.25"}, kSimRemaps));
  ASSERT_TRUE(waitFor(60,
                      [&] {
                        for (const auto& s : states.all())
                          if (parse(s)["iteration"].get<int>() >= 5) return true;
                        return false;
                      }))
      << "servoing did not start; logs in " << world.dir();
  ASSERT_TRUE(waitFor(5, [&] { return !twists.all().empty() && !isZero(twists.last()); }));
  const size_t before = twists.size();
  sim.stop();  // may take a while under load: the watchdog can fire before the process has gone
  size_t first_zero = 0;
  ASSERT_TRUE(waitFor(3, [&] {
    const auto all = twists.all();
    for (size_t i = before; i < all.size(); ++i)
      if (first_zero == 0 && isZero(all[i])) first_zero = i;
    return first_zero > 0 && isZero(all.back());
  })) << "no zero twist after the camera stopped";
  // From the last command computed on a frame to the watchdog's zero: the timeout (0.5 s), one watchdog period
  // (0.1 s) and scheduling slack.
  const auto arrivals = twists.arrivals();
  const double latency = std::chrono::duration<double>(arrivals[first_zero] - arrivals[first_zero - 1]).count();
  EXPECT_LT(latency, 0.5 + 0.5) << "zero twist later than the timeout allows";
  EXPECT_GE(latency, 0.5 - 0.05) << "the watchdog fired before its timeout";
  EXPECT_EQ(parse(states.last())["fault"].get<std::string>(), "no_fresh_frame");
  EXPECT_TRUE(servo.running()) << "the servo node must survive a lost camera";
}

// ~stop while the method computes: the zero twist leaves at once (it does not wait for the method to return), and
// the command being computed is never sent after it. Built-in ART-VS at 1440 x 1080 in its tiled phase on a 16 x 16
// grid computes for about 0.7 s a frame; a stop that waited for it would land, on average, half a computation late.
// A long step keeps the bound (0.3 of it) well above the scheduler's delays on a loaded machine: with the default
// grid (0.14 s a step) CI once saw three of five stops delayed 78-130 ms beside the slow ROS 2 tests.
TEST(Ros, StopAnswersWithAZeroTwistWhileTheMethodComputes) {
  requireRos();
  RosWorld world("stop");
  Inbox<geometry_msgs::TwistStamped> twists(world.nh(), "/artvs_servo_node/cmd_vel");
  Inbox<std_msgs::String> states(world.nh(), "/artvs_servo_node/state");
  world.start("artvs_servo_node",
              {"_method:=artvs", "_phase:=tiled", "_grid:=16", "_rotation_alignment:=false", "_timeout:=2.0"});
  world.start("artvs_sim_camera_node", concat({"_index:=0", "_mode:=free", "_rate:=15", "_judge:=false"}, kSimRemaps));
  ros::ServiceClient start = world.nh().serviceClient<std_srvs::Trigger>("/artvs_servo_node/start");
  ros::ServiceClient stop = world.nh().serviceClient<std_srvs::Trigger>("/artvs_servo_node/stop");
  ASSERT_TRUE(start.waitForExistence(ros::Duration(30)));
  ASSERT_TRUE(waitFor(60, [&] {  // the servo node holds the desired image and frames arrive
    for (const auto& s : states.all())
      if (parse(s)["has_desired"].get<bool>()) return true;
    return false;
  }));
  std::vector<double> method_ms, stop_ms;
  for (int cycle = 0; cycle < 5; ++cycle) {
    std_srvs::Trigger call;
    ASSERT_TRUE(start.call(call) && call.response.success) << call.response.message;
    states.clear();
    ASSERT_TRUE(waitFor(30,
                        [&] {
                          for (const auto& s : states.all())
                            if (parse(s)["iteration"].get<int>() >= 3) return true;
                          return false;
                        }))
        << "no servo iterations; logs in " << world.dir();
    for (const auto& s : states.all())
      if (parse(s)["iteration"].get<int>() > 0) method_ms.push_back(parse(s)["method_ms"].get<double>());
    // Stop at a moment unrelated to the frame clock.
    ros::WallDuration(0.013 * (cycle + 1)).sleep();
    const size_t before = twists.size();
    const auto asked = std::chrono::steady_clock::now();
    ASSERT_TRUE(stop.call(call) && call.response.success) << call.response.message;
    size_t zero = 0;
    ASSERT_TRUE(waitFor(5, [&] {
      const auto all = twists.all();
      for (size_t i = before; i < all.size() && zero == 0; ++i)
        if (isZero(all[i])) zero = i;
      return zero > 0;
    }));
    stop_ms.push_back(std::chrono::duration<double, std::milli>(twists.arrivals()[zero] - asked).count());
    ros::WallDuration(0.5).sleep();  // whatever the method was computing must not follow the zero
    const auto all = twists.all();
    for (size_t i = zero; i < all.size(); ++i)
      EXPECT_TRUE(isZero(all[i])) << "a command after ~stop (cycle " << cycle << ")";
  }
  std::sort(method_ms.begin(), method_ms.end());
  const double method_median = method_ms[method_ms.size() / 2];
  // The median of the five stops: a stop that waited for the method would take half a method step on average; one
  // stop delayed by the scheduler on a loaded machine (seen: 25-120 ms for the first under -j2) does not move it.
  std::vector<double> sorted_stops = stop_ms;
  std::sort(sorted_stops.begin(), sorted_stops.end());
  EXPECT_LT(sorted_stops[sorted_stops.size() / 2], 0.3 * method_median)
      << "stop waited for the method (median method " << method_median << " ms)";
  std::printf("stop -> zero twist: ");
  for (const double ms : stop_ms) std::printf("%.1f ", ms);
  std::printf("ms; method median %.1f ms\n", method_median);
}

// ~capture_desired keeps the frame's depth: the built-in default alignment (fine-1024-rectified) then rectifies,
// which a desired image from a topic or a file (no depth) cannot. The captured view aligned against itself: 0 deg.
TEST(Ros, CapturedDesiredViewKeepsItsDepthForTheRectifiedAlignment) {
  requireRos();
  RosWorld world("capture");
  Inbox<std_msgs::String> states(world.nh(), "/artvs_servo_node/state");
  world.start("artvs_servo_node", {"_method:=artvs", "_max_iterations:=2"});
  world.start("artvs_sim_camera_node", concat({"_index:=0", "_mode:=free", "_rate:=15", "_judge:=false"}, kSimRemaps));
  ros::ServiceClient capture = world.nh().serviceClient<std_srvs::Trigger>("/artvs_servo_node/capture_desired");
  ros::ServiceClient start = world.nh().serviceClient<std_srvs::Trigger>("/artvs_servo_node/start");
  ASSERT_TRUE(start.waitForExistence(ros::Duration(30)));
  const auto aligned = [&](double* tilt) {
    return waitFor(60, [&] {
      for (const auto& s : states.all())
        if (parse(s)["rotation_deg"].get<double>() >= 0) return *tilt = parse(s)["align_tilt_deg"].get<double>(), true;
      return false;
    });
  };
  // The sim camera's desired image (a topic: no depth) is scored unrectified.
  std_srvs::Trigger call;
  ASSERT_TRUE(waitFor(60,
                      [&] {
                        for (const auto& s : states.all())
                          if (parse(s)["has_desired"].get<bool>()) return true;
                        return false;
                      }))
      << "no desired image; logs in " << world.dir();
  ASSERT_TRUE(start.call(call) && call.response.success) << call.response.message;
  double tilt = 0;
  ASSERT_TRUE(aligned(&tilt)) << "no alignment; logs in " << world.dir();
  EXPECT_EQ(tilt, -1);
  // The captured frame comes with its depth: rectified (replacing the desired view stopped the run above).
  ASSERT_TRUE(capture.call(call) && call.response.success) << call.response.message;
  ASSERT_TRUE(start.call(call) && call.response.success) << call.response.message;
  double rotation = -1;
  ASSERT_TRUE(waitFor(60,
                      [&] {  // states of the run before may still arrive: wait for the rectified one
                        for (const auto& s : states.all())
                          if (parse(s)["align_tilt_deg"].get<double>() >= 0)
                            return rotation = parse(s)["rotation_deg"].get<double>(), true;
                        return false;
                      }))
      << "no rectified alignment after ~capture_desired; logs in " << world.dir();
  EXPECT_TRUE(rotation < 15 || rotation > 345) << "the captured view against the next frame: " << rotation;
}

// (c) Bad input from a misbehaving camera driver: a diagnostic on the state topic and a zero twist each time.
TEST(Ros, BadInputGivesADiagnosticAndAZeroTwist) {
  requireRos();
  RosWorld world("bad_input");
  Inbox<geometry_msgs::TwistStamped> twists(world.nh(), "/artvs_servo_node/cmd_vel");
  Inbox<std_msgs::String> states(world.nh(), "/artvs_servo_node/state");
  ros::NodeHandle& nh = world.nh();
  ros::Publisher colour = nh.advertise<sensor_msgs::Image>("/color/image_raw", 1);
  ros::Publisher depth = nh.advertise<sensor_msgs::Image>("/depth/image_raw", 1);
  ros::Publisher info = nh.advertise<sensor_msgs::CameraInfo>("/color/camera_info", 1);
  ros::Publisher desired = nh.advertise<sensor_msgs::Image>("/desired/image", 1, true);
  ChildProcess& servo = world.start("artvs_servo_node", {"_method:=orb", "_autostart:=true", "_timeout:=0.5"});
  // Every link connected before the first frame, both ways: a depth or camera info sent before its subscriber is
  // there is lost, and the synchroniser never answers that frame; a state published before this process's inbox is
  // connected is lost too, and the frame looks unanswered (both seen on a loaded machine; CI failed on the second).
  ASSERT_TRUE(waitFor(30, [&] {
    return colour.getNumSubscribers() > 0 && depth.getNumSubscribers() > 0 && info.getNumSubscribers() > 0 &&
           desired.getNumSubscribers() > 0 && states.connected() && twists.connected();
  }));

  const int w = 320, h = 240;
  cv::Mat image(h, w, CV_8UC3);
  cv::randu(image, 0, 255);
  std_msgs::Header header;
  header.frame_id = "camera_color_optical_frame";
  const auto infoMsg = [&](int width, int height) {
    sensor_msgs::CameraInfo m;
    m.header = header;
    m.width = static_cast<uint32_t>(width), m.height = static_cast<uint32_t>(height);
    m.K = {300, 0, width / 2.0, 0, 300, height / 2.0, 0, 0, 1};
    return m;
  };
  // One frame; the state and the twist it produced (the state carries the frame's stamp).
  int stamp_s = 1000;
  const auto send = [&](const sensor_msgs::Image& c, const sensor_msgs::Image& d, const sensor_msgs::CameraInfo& k) {
    twists.clear();
    states.clear();
    const ros::Time stamp(++stamp_s, 0);
    sensor_msgs::Image c2 = c, d2 = d;
    sensor_msgs::CameraInfo k2 = k;
    c2.header.stamp = d2.header.stamp = k2.header.stamp = stamp;
    info.publish(k2);
    depth.publish(d2);
    colour.publish(c2);
    std::string fault;
    const bool ok = waitFor(10, [&] {
      for (const auto& s : states.all()) {
        const nlohmann::json j = parse(s);
        if (j["stamp_ns"].get<uint64_t>() == stamp.toNSec()) fault = j["fault"].get<std::string>();
      }
      return !fault.empty() && !twists.all().empty();
    });
    EXPECT_TRUE(ok) << "no answer to a frame";
    for (const auto& t : twists.all()) EXPECT_TRUE(isZero(t)) << "non-zero twist on bad input";
    return fault;
  };
  const sensor_msgs::Image good_colour = ros_io::imageMessage(image, "bgr8", header);
  const sensor_msgs::Image good_depth = ros_io::imageMessage(cv::Mat(h, w, CV_32F, cv::Scalar(0.5)), "32FC1", header);
  const sensor_msgs::CameraInfo good_info = infoMsg(w, h);

  // No desired image yet.
  EXPECT_EQ(send(good_colour, good_depth, good_info), "no_desired_image");
  // An empty desired image is refused with its reason.
  states.clear();
  desired.publish(sensor_msgs::Image());
  ASSERT_TRUE(waitFor(5, [&] {
    for (const auto& s : states.all())
      if (parse(s)["fault"].get<std::string>().find("empty_desired_image") != std::string::npos) return true;
    return false;
  }));
  desired.publish(good_colour);
  ASSERT_TRUE(waitFor(5, [&] { return !states.all().empty() && parse(states.last())["has_desired"].get<bool>(); }));

  sensor_msgs::Image rgb16 =
      ros_io::imageMessage(cv::Mat(h, w, CV_16UC3, cv::Scalar(1000, 1000, 1000)), "rgb16", header);
  EXPECT_EQ(send(rgb16, good_depth, good_info).rfind("bad_image", 0), 0u);
  sensor_msgs::Image depth8 = ros_io::imageMessage(cv::Mat(h, w, CV_8U, cv::Scalar(5)), "mono8", header);
  EXPECT_EQ(send(good_colour, depth8, good_info).rfind("bad_depth", 0), 0u);
  sensor_msgs::Image small_depth =
      ros_io::imageMessage(cv::Mat(h / 2, w / 2, CV_32F, cv::Scalar(0.5)), "32FC1", header);
  EXPECT_EQ(send(good_colour, small_depth, good_info), "depth_size_mismatch");
  sensor_msgs::Image nan_depth = ros_io::imageMessage(cv::Mat(h, w, CV_32F, cv::Scalar(std::nan(""))), "32FC1", header);
  EXPECT_EQ(send(good_colour, nan_depth, good_info), "no_valid_depth");
  sensor_msgs::Image zero_mm = ros_io::imageMessage(cv::Mat(h, w, CV_16U, cv::Scalar(0)), "16UC1", header);
  EXPECT_EQ(send(good_colour, zero_mm, good_info), "no_valid_depth");
  EXPECT_EQ(send(good_colour, good_depth, infoMsg(640, 480)), "camera_info_mismatch");
  EXPECT_EQ(send(good_colour, good_depth, sensor_msgs::CameraInfo()).rfind("bad_camera_info", 0), 0u);

  // Colour and depth but no camera_info: no frame can be synchronised; the watchdog says which input is missing.
  ros::ServiceClient start = nh.serviceClient<std_srvs::Trigger>("/artvs_servo_node/start");
  std_srvs::Trigger call;
  ASSERT_TRUE(start.call(call));
  EXPECT_TRUE(call.response.success) << call.response.message;
  twists.clear();
  states.clear();
  for (int i = 0; i < 20; ++i) {
    sensor_msgs::Image c2 = good_colour, d2 = good_depth;
    c2.header.stamp = d2.header.stamp = ros::Time(++stamp_s, 0);
    depth.publish(d2);
    colour.publish(c2);
    ros::WallDuration(0.1).sleep();
  }
  ASSERT_TRUE(waitFor(3, [&] {
    for (const auto& s : states.all())
      if (parse(s)["fault"].get<std::string>() == "no_camera_info") return true;
    return false;
  })) << "the watchdog did not name the missing camera_info";
  for (const auto& t : twists.all()) EXPECT_TRUE(isZero(t));
  EXPECT_FALSE(twists.all().empty());
  EXPECT_TRUE(servo.running()) << "bad input must never take the node down";
}

// ROI mode on a robot: a box in the desired image turns it on; the built-in detector finds the target in the first
// frame, the flow tracker follows it, and the run closes in on the goal. A box outside the desired image refuses that
// image with the reason, and the ROI mode with a method that has none does not start.
TEST(Ros, RoiModeServoesInTheTrackedBoxAndRefusesABadBox) {
  requireRos();
  RosWorld world("roi");
  Inbox<std_msgs::String> states(world.nh(), "/artvs_servo_node/state");
  Inbox<geometry_msgs::TwistStamped> twists(world.nh(), "/artvs_servo_node/cmd_vel");
  const nlohmann::json got = runOverRos(
      world,
      {"_method:=artvs", "_index:=0", "_roi_box:=470,340,500,400", "_roi_tracker:=flow", "_external_alignment:=true",
       "_limits/ramp_in_s:=0", "_limits/max_linear:=1.0", "_limits/max_angular:=1.0"},
      {"_index:=0", "_instant_alignment:=true", "_max_frames:=40"}, 300);
  ASSERT_FALSE(got.is_null()) << "no result record in " << world.dir();
  int tracked = 0, detected = 0;
  for (const auto& m : states.all()) {
    const nlohmann::json j = parse(m);
    if (!j.contains("roi_source")) continue;
    const std::string source = j["roi_source"].get<std::string>();
    EXPECT_NE(source, "lost") << j.dump();
    EXPECT_EQ(j["fault"].get<std::string>().rfind("roi_lost", 0), std::string::npos) << j.dump();
    if (source == "tracker") ++tracked;
    if (source == "detector") ++detected;
    if (j["roi"].is_null()) continue;
    const auto box = j["roi"].get<std::vector<double>>();
    ASSERT_EQ(box.size(), 4u);
    EXPECT_GE(box[0], 0);
    EXPECT_GE(box[1], 0);
    EXPECT_GT(box[2], 8);
    EXPECT_GT(box[3], 8);
    EXPECT_LE(box[0] + box[2], 1440 + 1e-6);
    EXPECT_LE(box[1] + box[3], 1080 + 1e-6);
  }
  EXPECT_GE(detected, 1) << "the first frame and the one after the roll are detections";
  EXPECT_GE(tracked, 30) << "then the tracker follows the box";
  int moving = 0;
  for (const auto& t : twists.all()) {
    EXPECT_TRUE(ros_io::twistOf(t.twist).allFinite());
    moving += isZero(t) ? 0 : 1;
  }
  EXPECT_GE(moving, 30);
  EXPECT_LT(got["et_cm"].get<double>(), 0.9 * got["et0_cm"].get<double>()) << got.dump();

  // A box outside the desired image: that image is refused with the reason; the node keeps running.
  states.clear();
  ros::Publisher desired = world.nh().advertise<sensor_msgs::Image>("/desired/image", 1, true);
  ChildProcess& bad_box = world.start("artvs_servo_node", {"_method:=artvs", "_roi_box:=5000,5000,10,10"});
  ASSERT_TRUE(waitFor(30, [&] { return desired.getNumSubscribers() > 0 && states.connected(); }));
  cv::Mat image(480, 640, CV_8UC3);
  cv::randu(image, 0, 255);
  desired.publish(ros_io::imageMessage(image, "bgr8", std_msgs::Header()));
  EXPECT_TRUE(waitFor(30, [&] {
    for (const auto& s : states.all())
      if (parse(s)["fault"].get<std::string>().find("has no pixel inside the 640 x 480") != std::string::npos)
        return true;
    return false;
  })) << "the refusal names the box and the image size";
  EXPECT_TRUE(bad_box.running());
  bad_box.stop();

  // The ROI mode needs a ViT method: the node does not start.
  ChildProcess& orb = world.start("artvs_servo_node", {"_method:=orb", "_roi_box:=10,10,100,100"});
  EXPECT_NE(orb.wait(30), 0);
}

// (d) The UR adapter: camera-frame twist -> base-frame tool-point twist through tf, with numbers worked by hand.
TEST(Ros, UrAdapterChangesTheTwistFrameExactly) {
  requireRos();
  RosWorld world("ur_adapter");
  tf2_ros::StaticTransformBroadcaster tf;
  const auto transform = [](const std::string& parent, const std::string& child, double x, double y, double z,
                            const Eigen::Quaterniond& q) {
    geometry_msgs::TransformStamped t;
    t.header.stamp = ros::Time::now();
    t.header.frame_id = parent;
    t.child_frame_id = child;
    t.transform.translation.x = x, t.transform.translation.y = y, t.transform.translation.z = z;
    t.transform.rotation.x = q.x(), t.transform.rotation.y = q.y(), t.transform.rotation.z = q.z();
    t.transform.rotation.w = q.w();
    return t;
  };
  // tool0 at (0.5, 0, 0.4) in base, axes of base; the camera 0.1 m along the tool's x, rotated 90 deg about z:
  // camera axes in base: x_c = y_b, y_c = -x_b, z_c = z_b.
  const Eigen::Quaterniond identity = Eigen::Quaterniond::Identity();
  const Eigen::Quaterniond yaw90(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()));
  tf.sendTransform(std::vector<geometry_msgs::TransformStamped>{transform("base", "tool0", 0.5, 0, 0.4, identity),
                                                                transform("tool0", "camera", 0.1, 0, 0, yaw90)});
  Inbox<geometry_msgs::Twist> out(world.nh(), "/twist_controller/command");
  ros::Publisher in = world.nh().advertise<geometry_msgs::TwistStamped>("/cmd_vel", 1);
  world.start("artvs_ur_twist_adapter", {"_timeout:=0.5"});
  ASSERT_TRUE(waitFor(30, [&] { return in.getNumSubscribers() > 0; }));
  ros::WallDuration(1.0).sleep();  // the adapter's tf listener receives the static transforms

  std_msgs::Header h;
  h.frame_id = "camera";
  // A pure rotation about the camera's optical axis (w_c = (0, 0, 0.2)) plus v_c = (0.01, 0, 0) along x_c = y_b.
  // Base frame: w = (0, 0, 0.2); the camera centre moves with R v_c = (0, 0.01, 0); the tool point sits at
  // p_t - p_c = (-0.1, 0, 0) from the camera, so its velocity is (0, 0.01, 0) + w x (-0.1, 0, 0) = (0, -0.01, 0).
  Twist v;
  v << 0.01, 0, 0, 0, 0, 0.2;
  ASSERT_TRUE(waitFor(5,
                      [&] {
                        h.stamp = ros::Time::now();
                        in.publish(ros_io::twistMessage(v, h));
                        ros::WallDuration(0.05).sleep();
                        return out.size() > 0 && std::abs(out.last().angular.z) > 0;
                      }))
      << "no command from the adapter; logs in " << world.dir();
  const geometry_msgs::Twist got = out.last();
  EXPECT_NEAR(got.linear.x, 0.0, 1e-9);
  EXPECT_NEAR(got.linear.y, -0.01, 1e-9);
  EXPECT_NEAR(got.linear.z, 0.0, 1e-9);
  EXPECT_NEAR(got.angular.x, 0.0, 1e-9);
  EXPECT_NEAR(got.angular.y, 0.0, 1e-9);
  EXPECT_NEAR(got.angular.z, 0.2, 1e-9);
  // A rotation about the camera's x axis (= base y): w_b = (0, 0.1, 0); the tool point is offset (-0.1, 0, 0)
  // from the camera: v = w x (-0.1, 0, 0) = (0, 0, 0.01).
  Twist roll;
  roll << 0, 0, 0, 0.1, 0, 0;
  out.clear();
  h.stamp = ros::Time::now();
  in.publish(ros_io::twistMessage(roll, h));
  ASSERT_TRUE(waitFor(5, [&] { return out.size() > 0; }));
  const geometry_msgs::Twist r = out.last();
  EXPECT_NEAR(r.angular.y, 0.1, 1e-9);
  EXPECT_NEAR(r.angular.x, 0.0, 1e-9);
  EXPECT_NEAR(r.linear.z, 0.01, 1e-9);
  EXPECT_NEAR(r.linear.x, 0.0, 1e-9);
  // Unknown frame: zero. Silence: zero after the timeout.
  out.clear();
  h.frame_id = "nowhere";
  in.publish(ros_io::twistMessage(v, h));
  ASSERT_TRUE(waitFor(5, [&] { return out.size() > 0; }));
  EXPECT_EQ(ros_io::twistOf(out.last()).cwiseAbs().maxCoeff(), 0.0);
  out.clear();
  ASSERT_TRUE(waitFor(3, [&] { return out.size() > 0; })) << "no zero twist after the input went silent";
  EXPECT_EQ(ros_io::twistOf(out.last()).cwiseAbs().maxCoeff(), 0.0);
}

// (e) Grasp after convergence: the descent ends the configured offset before the target, then the gripper closes
// and the arm lifts. Start 3 cm off the goal so that the servo converges quickly (lock-step, half resolution).
TEST(RosSlow, GraspEndsAtTheExpectedHeight) {
  requireRos();
  RosWorld world("grasp");
  ros::param::set("/artvs_sim_camera_node/offset_from_desired", std::vector<double>{0.02, -0.01, -0.02});
  const double offset = 0.2, lift = 0.05;
  Inbox<std_msgs::Float64> gripper(world.nh(), "/gripper/command");
  const nlohmann::json got =
      runOverRos(world,
                 {"_method:=orb", "_grasp/enabled:=true", "_grasp/offset:=" + std::to_string(offset),
                  "_grasp/lift:=" + std::to_string(lift), "_grasp/speed:=0.05", "_grasp/close_wait_s:=0.5",
                  "_stop/early_stop_after:=30"},
                 {"_scale:=0.5"}, 300);
  ASSERT_FALSE(got.is_null());
  SCOPED_TRACE(got.dump());
  EXPECT_TRUE(got["converged"].get<bool>());
  EXPECT_TRUE(got["grasp_done"].get<bool>());
  EXPECT_TRUE(got["gripper_closed"].get<bool>());
  // The camera looks straight down at the poster (0.6 m below the goal): at the close it is `offset` above it.
  EXPECT_NEAR(got["depth_at_close_m"].get<double>(), offset, 0.005);
  EXPECT_NEAR(got["final_depth_m"].get<double>(), offset + lift, 0.005);
  EXPECT_EQ(gripper.size(), 1u);
}

// (f) A lock-step run recorded with rosbag and served again offline by the servo node gives the same twists.
TEST(RosSlow, RecordedRunReplaysToTheSameTwists) {
  requireRos();
  if (!std::filesystem::exists("/usr/bin/rosbag")) GTEST_SKIP() << "SKIPPED: rosbag not installed";
  RosWorld world("bag");
  const std::string bag = world.dir() + "/run.bag";
  ChildProcess& recorder =
      world.start("/usr/bin/rosbag", {"record", "-O", bag, "/color/image_raw", "/depth/image_raw", "/color/camera_info",
                                      "/desired/image", "/artvs_servo_node/cmd_vel"});
  ASSERT_TRUE(waitFor(20, [&] { return std::filesystem::exists(bag + ".active"); })) << "rosbag did not start";
  ros::WallDuration(1.0).sleep();  // its subscriptions reach the master
  const std::vector<std::string> servo_args = {"_method:=orb", "_index:=3"};
  const nlohmann::json got = runOverRos(world, servo_args, {"_index:=3", "_scale:=0.25", "_max_frames:=40"}, 300);
  ASSERT_FALSE(got.is_null());
  ros::WallDuration(1.0).sleep();
  recorder.stop(10);
  // rosbag's recorder (a child of the rosbag script) closes the bag after the script has exited.
  ASSERT_TRUE(waitFor(30, [&] { return std::filesystem::exists(bag) && !std::filesystem::exists(bag + ".active"); }))
      << "no bag written";

  const std::string replayed = world.dir() + "/replayed.jsonl";
  ChildProcess replay(concat({binary("artvs_servo_node"), "--bag", bag, "--out", replayed, "_autostart:=true",
                              "--colour", "/color/image_raw"},
                             servo_args),
                      world.dir() + "/replay.log");
  ASSERT_EQ(replay.wait(120), 0) << "replay failed; log in " << world.dir();

  // The recorded twists (rosbag's Python API would do; read them back with the node's own replay format instead:
  // the bag's cmd_vel messages through `rostopic echo -b`).
  const std::string echoed = world.dir() + "/recorded.txt";
  ChildProcess echo({"/usr/bin/rostopic", "echo", "-b", bag, "-p", "/artvs_servo_node/cmd_vel"}, echoed);
  ASSERT_EQ(echo.wait(120), 0);
  std::map<uint64_t, std::vector<double>> recorded;  // by stamp: the frame each twist answers
  std::ifstream rec(echoed);
  std::string line;
  while (std::getline(rec, line)) {
    if (line.empty() || line[0] == '%') continue;
    std::vector<std::string> cells;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) cells.push_back(cell);
    // %time, seq, stamp (ns), frame_id, linear x y z, angular x y z
    if (cells.size() != 10) continue;
    std::vector<double> v;
    for (size_t k = 4; k < 10; ++k) v.push_back(std::stod(cells[k]));
    recorded[std::stoull(cells[2])] = v;
  }
  std::ifstream rep(replayed);
  size_t replayed_count = 0;
  int moving = 0;
  while (std::getline(rep, line)) {
    const nlohmann::json j = nlohmann::json::parse(line);
    const auto v = j["twist"].get<std::vector<double>>();
    const auto it = recorded.find(j["stamp_ns"].get<uint64_t>());
    ASSERT_NE(it, recorded.end()) << "replayed a twist the live run did not send: " << line;
    for (size_t k = 0; k < 6; ++k) EXPECT_NEAR(v[k], it->second[k], 1e-12) << line;
    ++replayed_count;
    moving += std::abs(v[0]) + std::abs(v[5]) > 0 ? 1 : 0;
  }
  // Every frame of the run was answered, live and replayed (the live run adds only zero twists of its own:
  // the watchdog's after the camera stopped, and the shutdown's).
  EXPECT_GE(replayed_count, 39u);
  EXPECT_LE(recorded.size(), replayed_count + 2);
  EXPECT_GT(moving, 20) << "the run should have moved the camera";
}

}  // namespace
}  // namespace artvs
