// SROS2 over Cyclone's DDS Security plugins: with a keystore made here (openssl, tests/ros2/make_keystore.sh), the
// node takes frames and service calls from a participant whose certificate the keystore's CA signed, and ignores
// unauthenticated ones (a Cyclone camera and a Fast DDS peer): no frame of theirs is used, no call answered.
#include <gtest/gtest.h>

#include <fstream>
#include <mutex>

#include <nlohmann/json.hpp>

#include "artvs/node/node_messages.h"
#include "child_process.h"
#include "dds.h"
#include "dds_harness.h"
#include "ros2_convert.h"
#include "ros2_services.h"

namespace artvs {
namespace {

using testing::ChildProcess;
using testing::waitFor;

TEST(Ros2Security, OnlyAuthenticatedParticipantsDriveTheNode) {
  if (std::system("command -v openssl >/dev/null 2>&1") != 0) {
    if (std::getenv("CI") && std::string(std::getenv("CI")) == "true") FAIL() << "openssl is missing under CI=true";
    GTEST_SKIP() << "SKIPPED: openssl is not installed";
  }
  testing::useLoopbackDds();
  const auto dir = std::filesystem::temp_directory_path() / ("artvs_sros2_" + std::to_string(getpid()));
  std::filesystem::remove_all(dir);
  const std::string keystore = (dir / "keystore").string();
  ASSERT_EQ(std::system((std::string(ARTVS_SOURCE_DIR) + "/tests/ros2/make_keystore.sh " + keystore +
                         " /artvs_servo_node /test_peer")
                            .c_str()),
            0);
  const std::string bin = std::string(ARTVS_BINARY_DIR) + "/bin/";
  // The node, in its enclave.
  setenv("ROS_SECURITY_ENABLE", "true", 1);
  setenv("ROS_SECURITY_KEYSTORE", keystore.c_str(), 1);
  setenv("ROS_SECURITY_ENCLAVE_OVERRIDE", "/artvs_servo_node", 1);
  ChildProcess servo({bin + "artvs_ros2_servo_node", "--ros-args", "-p", "method:=orb"}, (dir / "servo.log").string());
  // Unauthenticated participants: a Cyclone camera and a Fast DDS peer, no keystore.
  unsetenv("ROS_SECURITY_ENABLE");
  // Lock-step with no servo answering: the same frame re-sent every 0.1 s until it gives up after 3 s.
  ChildProcess camera({bin + "artvs_ros2_sim_camera_node", "--ros-args", "-p", "scale:=0.25", "-p", "resend_after:=0.1",
                       "-p", "start_timeout:=3.0"},
                      (dir / "camera.log").string());
  setenv("ARTVS_PEER_MATCH_TIMEOUT_S", "6", 1);
  std::unique_ptr<ChildProcess> fast;
  const std::string frame = (dir / "frame.png").string();
#ifdef ARTVS_HAVE_FASTDDS_PEER
  fast =
      std::make_unique<ChildProcess>(std::vector<std::string>{bin + "artvs_fastdds_peer", (dir / "fast.jsonl").string(),
                                                              "100", "100", "40", "30", frame},
                                     (dir / "fast.log").string());
#endif
  unsetenv("ARTVS_PEER_MATCH_TIMEOUT_S");
  // This process: authenticated, in its own enclave.
  setenv("ROS_SECURITY_ENABLE", "true", 1);
  setenv("ROS_SECURITY_ENCLAVE_OVERRIDE", "/test_peer", 1);
  dds::Participant peer("artvs_test_peer");
  std::mutex m;
  std::vector<nlohmann::json> states;
  dds::Reader<ros2::String> state(peer, "rt/artvs_servo_node/state", std_msgs_msg_dds__String__desc,
                                  dds::Profile::Latched, 10,
                                  [&](std::shared_ptr<const ros2::String> s, const dds_sample_info_t&) {
                                    std::lock_guard<std::mutex> l(m);
                                    states.push_back(nlohmann::json::parse(s->data));
                                  });
  const auto faults = [&](const std::string& what) {
    std::lock_guard<std::mutex> l(m);
    int n = 0;
    for (const auto& s : states) n += s.value("fault", "") == what;
    return n;
  };
  // The unauthenticated camera runs for ~6 s: none of its frames reaches the node (a frame would give a
  // no_desired_image fault on the state topic, which this authenticated reader would see).
  EXPECT_EQ(camera.wait(60), 0);
  EXPECT_EQ(faults("no_desired_image"), 0);
  if (fast) {
    EXPECT_EQ(fast->wait(30), 3) << "the Fast DDS peer matched the secured node";  // 3: never matched
  }

  // The authenticated participant's frame is used, and its service call answered.
  dds::Writer<ros2::Image> colour(peer, "rt/color/image_raw", sensor_msgs_msg_dds__Image__desc, dds::Profile::Default,
                                  1);
  dds::Writer<ros2::Image> depth(peer, "rt/depth/image_raw", sensor_msgs_msg_dds__Image__desc, dds::Profile::Default,
                                 1);
  dds::Writer<ros2::CameraInfo> info(peer, "rt/color/camera_info", sensor_msgs_msg_dds__CameraInfo__desc,
                                     dds::Profile::Default, 1);
  ASSERT_TRUE(waitFor(30, [&] { return colour.matched() > 0 && depth.matched() > 0 && info.matched() > 0; }))
      << "the authenticated peer was not matched";
  const cv::Mat image(60, 80, CV_8UC3, cv::Scalar(10, 20, 30));
  node::StampNs stamp = 1000000000;
  EXPECT_TRUE(waitFor(20, [&] {
    const node::Header h{stamp += 1000000, "camera_color_optical_frame"};
    const node::ImageMessage c = node::imageMessage(image, h);
    const node::ImageMessage d = node::imageMessage(cv::Mat(60, 80, CV_32F, cv::Scalar(0.5)), h);
    ros2::CameraInfoStorage k;
    ros2::fillCameraInfo({h, 60, 80, {80, 0, 40, 0, 80, 30, 0, 0, 1}}, k);
    info.write(k.msg);
    depth.write(ros2::imageStruct(d));
    colour.write(ros2::imageStruct(c));
    return waitFor(0.5, [&] { return faults("no_desired_image") > 0; });
  }));
  dds::Writer<std_srvs_srv_dds__Trigger_Request_> request(
      peer, "rq/artvs_servo_node/resetRequest", std_srvs_srv_dds__Trigger_Request__desc, dds::Profile::Default, 10);
  std::atomic<int> replies{0};
  dds::Reader<std_srvs_srv_dds__Trigger_Response_> reply(
      peer, "rr/artvs_servo_node/resetReply", std_srvs_srv_dds__Trigger_Response__desc, dds::Profile::Default, 10,
      [&](std::shared_ptr<const std_srvs_srv_dds__Trigger_Response_> r, const dds_sample_info_t&) {
        if (r->guid_ == 42 && r->success) ++replies;
      });
  EXPECT_TRUE(waitFor(20, [&] {
    if (request.matched() == 0) return false;
    request.write(std_srvs_srv_dds__Trigger_Request_{42, 1, 0});
    return waitFor(1, [&] { return replies > 0; });
  }));
  EXPECT_TRUE(servo.running());
  servo.stop();
  unsetenv("ROS_SECURITY_ENABLE");
  unsetenv("ROS_SECURITY_KEYSTORE");
  unsetenv("ROS_SECURITY_ENCLAVE_OVERRIDE");
  if (HasFailure()) {
    for (const char* log : {"servo.log", "camera.log", "fast.log"})
      std::cerr << log << ":\n" << std::ifstream(dir / log).rdbuf() << '\n';
  } else {
    std::filesystem::remove_all(dir);
  }
}

TEST(Ros2Security, EnforceRefusesAnIncompleteKeystore) {
  testing::useLoopbackDds();
  setenv("ROS_SECURITY_ENABLE", "true", 1);
  setenv("ROS_SECURITY_KEYSTORE", "/nonexistent/keystore", 1);
  unsetenv("ROS_SECURITY_STRATEGY");
  EXPECT_THROW(dds::Participant("artvs_test_peer"), std::runtime_error);
  setenv("ROS_SECURITY_STRATEGY", "Permissive", 1);  // runs unsecured, with a warning
  EXPECT_NO_THROW(dds::Participant("artvs_test_peer"));
  unsetenv("ROS_SECURITY_ENABLE");
  unsetenv("ROS_SECURITY_KEYSTORE");
  unsetenv("ROS_SECURITY_STRATEGY");
}

}  // namespace
}  // namespace artvs
