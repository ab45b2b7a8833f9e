// artvs_ros2_sim_camera_node: the simulated camera-robot (src/artvs/node/sim_camera.h) over ROS 2's DDS, with no
// ROS 2 install (docs/ros2.md): `artvs_ros2_sim_camera_node --ros-args -p index:=5 -r cmd_vel:=/artvs_servo_node/...`.
// Topics, parameters and exit code are the ROS 1 node's (ros/src/sim_camera_node.cpp); this file is its DDS
// transport: the topics, /tf, and a queue that hands the samples Cyclone receives to the core on its own thread.
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <csignal>
#include <cstdio>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include <Eigen/Geometry>

#include "artvs/node/servo_core.h"
#include "artvs/node/sim_camera.h"
#include "dds.h"
#include "job_queue.h"
#include "ros2_args.h"
#include "ros2_convert.h"

namespace {

std::atomic<bool> g_stop{false};
void onSignal(int) { g_stop = true; }

using namespace artvs;
using node::StampNs;
using ros2::CameraInfo;
using ros2::Image;

class Ros2SimCamera final : public node::SimCameraTransport {
 public:
  explicit Ros2SimCamera(const ros2::RosArgs& args) : p_(args.node_name, args.ns) {
    for (const auto& [from, to] : args.remaps) p_.remap(from, to);
    // Reliable (Default), not SensorData: in lock-step each frame waits for its twist, and a frame lost on loopback
    // would stall the trial until the resend; a best-effort reader (the servo node's) still matches these writers.
    colour_ = std::make_unique<dds::Writer<Image>>(p_, rt("color/image_raw"), sensor_msgs_msg_dds__Image__desc,
                                                   dds::Profile::Default, 1);
    depth_ = std::make_unique<dds::Writer<Image>>(p_, rt("depth/image_raw"), sensor_msgs_msg_dds__Image__desc,
                                                  dds::Profile::Default, 1);
    info_ = std::make_unique<dds::Writer<CameraInfo>>(p_, rt("color/camera_info"),
                                                      sensor_msgs_msg_dds__CameraInfo__desc, dds::Profile::Default, 1);
    desired_ = std::make_unique<dds::Writer<Image>>(p_, rt("desired/image"), sensor_msgs_msg_dds__Image__desc,
                                                    dds::Profile::Latched, 1);
    result_ = std::make_unique<dds::Writer<ros2::String>>(p_, rt("~/trial_result"), std_msgs_msg_dds__String__desc,
                                                          dds::Profile::Latched, 1);
    tf_ = std::make_unique<dds::Writer<ros2::TFMessage>>(p_, rt("/tf"), tf2_msgs_msg_dds__TFMessage__desc,
                                                         dds::Profile::Default, 100);
    // Samples are queued here and reach the core only inside spinFor(), that is in SimCamera::run(), after attach().
    twist_ = std::make_unique<dds::Reader<ros2::TwistStamped>>(
        p_, rt("cmd_vel"), geometry_msgs_msg_dds__TwistStamped__desc, dds::Profile::Default, 10,
        [this](std::shared_ptr<const ros2::TwistStamped> m, const dds_sample_info_t&) {
          const node::TwistMessage t = ros2::twistOf(*m);
          enqueue([this, t] { camera_->onTwist(t); });
        });
    roll_ = std::make_unique<dds::Reader<ros2::Float64>>(
        p_, rt("alignment_roll"), std_msgs_msg_dds__Float64__desc, dds::Profile::Default, 10,
        [this](std::shared_ptr<const ros2::Float64> m, const dds_sample_info_t&) {
          const double roll = m->data;
          enqueue([this, roll] { camera_->onRoll(roll); });
        });
    state_ = std::make_unique<dds::Reader<ros2::String>>(
        p_, rt("servo_state"), std_msgs_msg_dds__String__desc, dds::Profile::Latched, 50,
        [this](std::shared_ptr<const ros2::String> m, const dds_sample_info_t&) {
          std::string json = m->data ? m->data : "";
          enqueue([this, json = std::move(json)] { camera_->onState(json); });
        });
    gripper_ = std::make_unique<dds::Reader<ros2::Float64>>(
        p_, rt("gripper/command"), std_msgs_msg_dds__Float64__desc, dds::Profile::Latched, 1,
        [this](std::shared_ptr<const ros2::Float64>, const dds_sample_info_t&) {
          enqueue([this] { camera_->onGripper(); });
        });
  }

  ~Ros2SimCamera() override {
    // Readers first: no callback into a queue that is going away.
    twist_.reset();
    roll_.reset();
    state_.reset();
    gripper_.reset();
  }

  void attach(node::SimCamera& camera) { camera_ = &camera; }

  void publishFrame(const node::ImageMessage& colour, const node::ImageMessage& depth,
                    const node::CameraInfoMessage& info, const Pose& wMc, const std::string& world_frame) override {
    std::string parent = world_frame, child = colour.header.frame_id;
    geometry_msgs_msg_dds__TransformStamped_ t{};
    t.header.stamp = ros2::timeOf(colour.header.stamp_ns);
    t.header.frame_id = parent.data();
    t.child_frame_id = child.data();
    const Eigen::Quaterniond q(wMc.rotation());
    t.transform.translation = {wMc.translation().x(), wMc.translation().y(), wMc.translation().z()};
    t.transform.rotation = {q.x(), q.y(), q.z(), q.w()};
    ros2::TFMessage tf{};
    tf.transforms = {1, 1, &t, false};
    tf_->write(tf);
    ros2::CameraInfoStorage ci;
    ros2::fillCameraInfo(info, ci);
    info_->write(ci.msg);
    depth_->write(ros2::imageStruct(depth));
    colour_->write(ros2::imageStruct(colour));
  }
  void publishDesired(const node::ImageMessage& desired) override { desired_->write(ros2::imageStruct(desired)); }
  void publishResult(const std::string& json) override {
    ros2::String s{const_cast<char*>(json.c_str())};
    result_->write(s);
  }
  bool servoSubscribed() override { return colour_->matched() > 0; }
  bool spinFor(double seconds, const std::function<bool()>& done) override {
    const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    do {  // one pass at least: a camera behind its rate still reads the servo
      for (auto& job : jobs_.take(std::chrono::milliseconds(1)))
        if (camera_) job();
      if (done()) return true;
    } while (!g_stop && std::chrono::steady_clock::now() < until);
    return done();
  }
  bool ok() override { return !g_stop; }
  StampNs now() override { return node::systemNow(); }

 private:
  std::string rt(const std::string& ros_name) const { return "rt" + p_.resolve(ros_name); }
  // On Cyclone's receive thread: the core is not thread-safe, so the sample waits for spinFor().
  void enqueue(ros2::JobQueue::Job job) { jobs_.push(std::move(job)); }

  dds::Participant p_;
  node::SimCamera* camera_ = nullptr;
  std::unique_ptr<dds::Writer<Image>> colour_, depth_, desired_;
  std::unique_ptr<dds::Writer<CameraInfo>> info_;
  std::unique_ptr<dds::Writer<ros2::String>> result_;
  std::unique_ptr<dds::Writer<ros2::TFMessage>> tf_;
  ros2::JobQueue jobs_;
  std::unique_ptr<dds::Reader<ros2::TwistStamped>> twist_;
  std::unique_ptr<dds::Reader<ros2::Float64>> roll_, gripper_;
  std::unique_ptr<dds::Reader<ros2::String>> state_;
};

}  // namespace

int main(int argc, char** argv) {
  try {
    const ros2::RosArgs args = ros2::parseRosArgs(argc, argv, "artvs_sim_camera_node");
    std::signal(SIGINT, onSignal);
    std::signal(SIGTERM, onSignal);
    Ros2SimCamera transport(args);
    node::SimCamera camera(args.params, transport);
    transport.attach(camera);
    const int rc = camera.run();
    std::this_thread::sleep_for(std::chrono::milliseconds(300));  // let the latched result reach its subscribers
    return rc;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "artvs_sim_camera_node: %s\n", e.what());
    return 1;
  }
}
