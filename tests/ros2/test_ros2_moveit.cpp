// The MoveIt Servo output as a process over DDS: tool-frame twists re-sent at its rate with fresh stamps while the
// servo node's command is valid, a zero within one period of a fault, one zero and silence when commands stop, a
// zero on shutdown; the camera-to-tool transform from /tf_static.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <chrono>
#include <fstream>
#include <mutex>

#include <nlohmann/json.hpp>

#include "artvs/live/twist_frame.h"
#include "artvs/node/servo_core.h"
#include "child_process.h"
#include "dds.h"
#include "dds_harness.h"
#include "ros2_convert.h"

namespace artvs {
namespace {

using testing::ChildProcess;
using testing::waitFor;

double wallNow() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

struct Out {
  node::TwistMessage twist;
  double wall;                   // steady clock, when received
  node::StampNs received_stamp;  // system clock, when received
};

geometry_msgs_msg_dds__TransformStamped_ transformStamped(const char* parent, const char* child, const Pose& p) {
  geometry_msgs_msg_dds__TransformStamped_ t{};
  t.header.frame_id = const_cast<char*>(parent);
  t.child_frame_id = const_cast<char*>(child);
  t.transform.translation = {p.translation().x(), p.translation().y(), p.translation().z()};
  const Eigen::Quaterniond q(p.linear());
  t.transform.rotation = {q.x(), q.y(), q.z(), q.w()};
  return t;
}

TEST(Ros2MoveitServo, ToolFrameStreamAtItsRateAndZeroOnEveryFault) {
  testing::useLoopbackDds();
  const auto dir = std::filesystem::temp_directory_path() / ("artvs_moveit_" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  dds::Participant peer("artvs_test_robot");
  std::mutex m;
  std::vector<Out> got;
  dds::Reader<ros2::TwistStamped> reader(peer, "rt/servo_node/delta_twist_cmds",
                                         geometry_msgs_msg_dds__TwistStamped__desc, dds::Profile::Default,
                                         10,  // MoveIt Servo's profile
                                         [&](std::shared_ptr<const ros2::TwistStamped> t, const dds_sample_info_t&) {
                                           std::lock_guard<std::mutex> l(m);
                                           got.push_back({ros2::twistOf(*t), wallNow(), node::systemNow()});
                                         });
  dds::Writer<ros2::TwistStamped> cmd(peer, "rt/artvs_servo_node/cmd_vel", geometry_msgs_msg_dds__TwistStamped__desc,
                                      dds::Profile::Default, 10);
  dds::Writer<ros2::TFMessage> tf_static(peer, "rt/tf_static", tf2_msgs_msg_dds__TFMessage__desc, dds::Profile::Latched,
                                         1);
  // tool0 -> camera_link (0.1 m along z) -> camera_color_optical_frame (90 degrees about z).
  Pose link = Pose::Identity(), optical = Pose::Identity();
  link.translation() = Eigen::Vector3d(0, 0, 0.1);
  optical.linear() = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  geometry_msgs_msg_dds__TransformStamped_ chain[2] = {
      transformStamped("tool0", "camera_link", link),
      transformStamped("camera_link", "camera_color_optical_frame", optical)};
  ros2::TFMessage tf{{2, 2, chain, false}};
  tf_static.write(tf);

  ChildProcess relay({std::string(ARTVS_BINARY_DIR) + "/bin/artvs_ros2_moveit_servo_output", "--ros-args", "-r",
                      "cmd_vel:=/artvs_servo_node/cmd_vel", "-p", "timeout:=0.3", "-p", "rate:=100.0"},
                     (dir / "relay.log").string());
  ASSERT_TRUE(waitFor(20, [&] { return cmd.matched() > 0; }));
  std::this_thread::sleep_for(std::chrono::milliseconds(300));  // /tf_static reaches the relay (transient local)

  Twist v = Twist::Zero();
  v[3] = 0.2;  // about the camera's x axis
  const Twist expected = twistInFrame(v, link * optical);
  const auto send = [&](const Twist& t) {
    const node::TwistMessage command{{node::systemNow(), "camera_color_optical_frame"}, t};
    cmd.write(ros2::twistStruct(command));
  };
  // The servo node's ~10 Hz commands for 1.5 s; the relay's stream is measured over the last second.
  const double t0 = wallNow();
  while (wallNow() - t0 < 1.5) {
    send(v);
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  {
    std::lock_guard<std::mutex> l(m);
    int n = 0;
    double worst_age = 0;
    for (const Out& o : got) {
      if (o.wall < t0 + 0.5) continue;
      ++n;
      worst_age = std::max(worst_age, (o.received_stamp - o.twist.header.stamp_ns) * 1e-9);
      EXPECT_EQ(o.twist.header.frame_id, "tool0");
      EXPECT_TRUE(o.twist.twist.isApprox(expected, 1e-12)) << o.twist.twist.transpose();
    }
    std::printf("moveit servo output: %d twists in the last second (rate 100), worst stamp age %.1f ms\n", n,
                worst_age * 1e3);
    EXPECT_GE(n, 70);            // 100 Hz, on a loaded 2-core machine
    EXPECT_LE(n, 100 + 10 + 5);  // the re-sends, plus each of the 10 commands sent at once on arrival
    EXPECT_LT(worst_age, 0.05);  // a fresh stamp on every re-send
  }
  // A fault (the servo node's zero): zero within one period, nothing non-zero after it.
  size_t before = 0;
  {
    std::lock_guard<std::mutex> l(m);
    before = got.size();
  }
  const double fault_at = wallNow();
  send(Twist::Zero());
  ASSERT_TRUE(waitFor(1, [&] {
    std::lock_guard<std::mutex> l(m);
    for (size_t i = before; i < got.size(); ++i)
      if (got[i].twist.twist.isZero(0)) return true;
    return false;
  }));
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  {
    std::lock_guard<std::mutex> l(m);
    size_t first_zero = before;
    while (!got[first_zero].twist.twist.isZero(0)) ++first_zero;
    EXPECT_LT(got[first_zero].wall - fault_at, 0.02 + 0.03);  // one period, and loopback's delivery
    for (size_t i = first_zero; i < got.size(); ++i) EXPECT_TRUE(got[i].twist.twist.isZero(0));
    EXPECT_LE(got.size() - first_zero, 1u);  // one zero, not re-sent
  }
  // Commands stop: one zero after the timeout (0.3 s), then silence.
  send(v);
  const double last_command = wallNow();
  std::this_thread::sleep_for(std::chrono::milliseconds(800));
  {
    std::lock_guard<std::mutex> l(m);
    ASSERT_FALSE(got.empty());
    EXPECT_TRUE(got.back().twist.twist.isZero(0));
    EXPECT_LT(got.back().wall - last_command, 0.3 + 0.05);
    EXPECT_GT(got.back().wall - last_command, 0.29);
  }
  // Shutdown: the last word is a zero.
  send(v);
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  EXPECT_EQ(relay.stop(), 0);
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  {
    std::lock_guard<std::mutex> l(m);
    EXPECT_TRUE(got.back().twist.twist.isZero(0));
  }
  if (HasFailure()) std::cerr << std::ifstream(dir / "relay.log").rdbuf();
  std::filesystem::remove_all(dir);
}

// docs/ros2.md's two commands for the reference robot, as typed (configs/ros2/ur_realsense.yaml, RealSense's topic
// names remapped): both programs start on the file, the servo node takes frames on the remapped topics, and the
// output relays its twist to MoveIt Servo's topic in tool0.
TEST(Ros2MoveitServo, TheDocsCommandsForTheReferenceRobotRunAsTyped) {
  testing::useLoopbackDds();
  const auto dir = std::filesystem::temp_directory_path() / ("artvs_ur_" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  const std::string bin = std::string(ARTVS_BINARY_DIR) + "/bin/";
  const std::string params = std::string(ARTVS_SOURCE_DIR) + "/configs/ros2/ur_realsense.yaml";
  ChildProcess servo({bin + "artvs_ros2_servo_node", "--ros-args", "--params-file", params, "-r",
                      "color/image_raw:=/camera/camera/color/image_raw", "-r",
                      "depth/image_raw:=/camera/camera/aligned_depth_to_color/image_raw", "-r",
                      "color/camera_info:=/camera/camera/color/camera_info"},
                     (dir / "servo.log").string());
  ChildProcess relay({bin + "artvs_ros2_moveit_servo_output", "--ros-args", "--params-file", params, "-r",
                      "cmd_vel:=/artvs_servo_node/cmd_vel"},
                     (dir / "relay.log").string());
  dds::Participant peer("artvs_test_robot");
  std::mutex m;
  std::vector<node::TwistMessage> out;
  std::vector<std::string> faults;
  dds::Reader<ros2::TwistStamped> moveit(peer, "rt/servo_node/delta_twist_cmds",
                                         geometry_msgs_msg_dds__TwistStamped__desc, dds::Profile::Default, 10,
                                         [&](std::shared_ptr<const ros2::TwistStamped> t, const dds_sample_info_t&) {
                                           std::lock_guard<std::mutex> l(m);
                                           out.push_back(ros2::twistOf(*t));
                                         });
  dds::Reader<ros2::String> state(peer, "rt/artvs_servo_node/state", std_msgs_msg_dds__String__desc,
                                  dds::Profile::Latched, 10,
                                  [&](std::shared_ptr<const ros2::String> s, const dds_sample_info_t&) {
                                    std::lock_guard<std::mutex> l(m);
                                    faults.push_back(nlohmann::json::parse(s->data).value("fault", ""));
                                  });
  dds::Writer<ros2::Image> colour(peer, "rt/camera/camera/color/image_raw", sensor_msgs_msg_dds__Image__desc,
                                  dds::Profile::Default, 1);
  dds::Writer<ros2::Image> depth(peer, "rt/camera/camera/aligned_depth_to_color/image_raw",
                                 sensor_msgs_msg_dds__Image__desc, dds::Profile::Default, 1);
  dds::Writer<ros2::CameraInfo> info(peer, "rt/camera/camera/color/camera_info", sensor_msgs_msg_dds__CameraInfo__desc,
                                     dds::Profile::Default, 1);
  dds::Writer<ros2::TFMessage> tf_static(peer, "rt/tf_static", tf2_msgs_msg_dds__TFMessage__desc, dds::Profile::Latched,
                                         1);
  geometry_msgs_msg_dds__TransformStamped_ t =
      transformStamped("tool0", "camera_color_optical_frame", Pose::Identity());
  tf_static.write(ros2::TFMessage{{1, 1, &t, false}});
  ASSERT_TRUE(waitFor(20, [&] { return colour.matched() > 0 && depth.matched() > 0 && info.matched() > 0; }))
      << "the servo node does not read the remapped RealSense topics";
  // A frame on RealSense's topics: the file gives no goal image, so the node answers with that fault (it ran it).
  node::StampNs stamp = node::systemNow();
  EXPECT_TRUE(waitFor(10, [&] {
    stamp = std::max(stamp + 1000000, node::systemNow());  // fresh: the file's max_stamp_age is 0.3 s
    const node::Header h{stamp, "camera_color_optical_frame"};
    ros2::CameraInfoStorage k;
    ros2::fillCameraInfo({h, 60, 80, {80, 0, 40, 0, 80, 30, 0, 0, 1}}, k);
    const node::ImageMessage c = node::imageMessage(cv::Mat(60, 80, CV_8UC3, cv::Scalar(1, 2, 3)), h);
    const node::ImageMessage d = node::imageMessage(cv::Mat(60, 80, CV_32F, cv::Scalar(0.5)), h);
    info.write(k.msg);
    depth.write(ros2::imageStruct(d));
    colour.write(ros2::imageStruct(c));
    return waitFor(0.3, [&] {
      std::lock_guard<std::mutex> l(m);
      return std::find(faults.begin(), faults.end(), "no_desired_image") != faults.end();
    });
  }));
  // The servo node's command, as the output relays it to MoveIt Servo.
  dds::Writer<ros2::TwistStamped> cmd(peer, "rt/artvs_servo_node/cmd_vel", geometry_msgs_msg_dds__TwistStamped__desc,
                                      dds::Profile::Default, 10);
  Twist v = Twist::Zero();
  v[0] = 0.01;
  EXPECT_TRUE(waitFor(10, [&] {
    const node::TwistMessage command{{node::systemNow(), "camera_color_optical_frame"}, v};
    cmd.write(ros2::twistStruct(command));
    return waitFor(0.3, [&] {
      std::lock_guard<std::mutex> l(m);
      return !out.empty() && out.back().header.frame_id == "tool0" && out.back().twist[0] == 0.01;
    });
  }));
  EXPECT_TRUE(servo.running());
  EXPECT_TRUE(relay.running());
  if (HasFailure()) {
    for (const std::string& f : faults) std::cerr << "servo state fault: " << f << '\n';
    std::cerr << std::ifstream(dir / "servo.log").rdbuf() << '\n' << std::ifstream(dir / "relay.log").rdbuf() << '\n';
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace artvs
