// artvs_ros2_moveit_servo_output: the servo node's camera-frame twists (`cmd_vel`, remap it to
// /artvs_servo_node/cmd_vel) as MoveIt Servo's input: geometry_msgs/TwistStamped in the tool frame on
// /servo_node/delta_twist_cmds, re-sent at `rate` Hz with fresh stamps while the command is valid, one zero at once
// on every fault, and a zero on shutdown (src/artvs/node/twist_relay.h). The camera-to-tool transform comes from
// the `camera_to_tool` parameter ([x, y, z, qx, qy, qz, qw], the camera optical frame in the tool frame) or from
// /tf_static (realsense2_camera and the robot description publish the chain there).
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <mutex>
#include <thread>

#include <spdlog/spdlog.h>

#include "artvs/core/error.h"
#include "artvs/node/twist_relay.h"
#include "dds.h"
#include "ros2_args.h"
#include "ros2_convert.h"

namespace {

std::atomic<bool> g_stop{false};
void onSignal(int) { g_stop = true; }

using namespace artvs;

double wallSeconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

Pose poseOf(const geometry_msgs_msg_dds__Transform_& t) {
  Pose p = Pose::Identity();
  p.translation() = Eigen::Vector3d(t.translation.x, t.translation.y, t.translation.z);
  const Eigen::Quaterniond q(t.rotation.w, t.rotation.x, t.rotation.y, t.rotation.z);
  p.linear() = q.normalized().toRotationMatrix();
  return p;
}

node::TwistRelayConfig relayConfig(const node::ParamLookup& p) {
  node::TwistRelayConfig c;
  c.tool_frame = node::param(p, "tool_frame", c.tool_frame);
  c.rate_hz = node::param(p, "rate", c.rate_hz);
  c.timeout_s = node::param(p, "timeout", c.timeout_s);
  c.max_linear = node::param(p, "max_linear", c.max_linear);
  c.max_angular = node::param(p, "max_angular", c.max_angular);
  if (const auto v = node::numbers(p, "camera_to_tool")) {
    if (v->size() != 7) throw Error("~camera_to_tool must be [x, y, z, qx, qy, qz, qw]");
    const Eigen::Quaterniond q((*v)[6], (*v)[3], (*v)[4], (*v)[5]);
    if (std::abs(q.norm() - 1) > 1e-3) throw Error("~camera_to_tool's quaternion is not unit");
    c.tool_from_camera = Eigen::Translation3d((*v)[0], (*v)[1], (*v)[2]) * q.normalized();
  }
  return c;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    const ros2::RosArgs args = ros2::parseRosArgs(argc, argv, "artvs_moveit_servo_output");
    std::signal(SIGINT, onSignal);
    std::signal(SIGTERM, onSignal);
    dds::Participant p(args.node_name, args.ns);
    for (const auto& [from, to] : args.remaps) p.remap(from, to);
    const std::string output = node::param(args.params, "output_topic", "/servo_node/delta_twist_cmds");
    // MoveIt Servo's subscriber is reliable: so is this writer (a best-effort one would not match it).
    dds::Writer<ros2::TwistStamped> out(p, "rt" + p.resolve(output), geometry_msgs_msg_dds__TwistStamped__desc,
                                        dds::Profile::Default, 10);
    const node::TwistRelayConfig config = relayConfig(args.params);
    std::mutex mutex;  // the relay is fed by Cyclone's receive thread and ticked by this one
    node::TwistRelay relay(
        config,
        [&out](const node::TwistMessage& t, const std::string& why) {
          if (why != "command" && why != "resend") spdlog::warn("artvs_moveit_servo_output: zero sent ({})", why);
          out.write(ros2::twistStruct(t));
        },
        node::systemNow, wallSeconds);
    dds::Reader<ros2::TFMessage> tf_static(
        p, "rt/tf_static", tf2_msgs_msg_dds__TFMessage__desc, dds::Profile::Latched, 100,
        [&](std::shared_ptr<const ros2::TFMessage> m, const dds_sample_info_t&) {
          std::lock_guard<std::mutex> lock(mutex);
          for (uint32_t i = 0; i < m->transforms._length; ++i) {
            const auto& t = m->transforms._buffer[i];
            if (t.header.frame_id && t.child_frame_id)
              relay.transforms().set(t.header.frame_id, t.child_frame_id, poseOf(t.transform));
          }
        });
    dds::Reader<ros2::TwistStamped> in(p, "rt" + p.resolve("cmd_vel"), geometry_msgs_msg_dds__TwistStamped__desc,
                                       dds::Profile::Default, 10,
                                       [&](std::shared_ptr<const ros2::TwistStamped> m, const dds_sample_info_t&) {
                                         std::lock_guard<std::mutex> lock(mutex);
                                         relay.onCommand(ros2::twistOf(*m));
                                       });
    const auto period = std::chrono::duration_cast<std::chrono::steady_clock::duration>(
        std::chrono::duration<double>(1.0 / config.rate_hz));
    auto next = std::chrono::steady_clock::now();
    while (!g_stop) {
      next += period;
      std::this_thread::sleep_until(next);
      std::lock_guard<std::mutex> lock(mutex);
      relay.tick();
    }
    {
      std::lock_guard<std::mutex> lock(mutex);
      relay.stop("node_shutdown");  // the last word to the arm
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(200));  // let the zero leave
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "artvs_ros2_moveit_servo_output: %s\n", e.what());
    return 1;
  }
}
