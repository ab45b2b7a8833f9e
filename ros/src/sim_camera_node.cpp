// artvs_sim_camera_node: the library's renderer as a ROS camera on a robot that executes twists (docs/ros.md).
// It renders colour, depth and camera_info of the benchmark scene from the camera pose, integrates the twists it
// receives and judges the trial with the ground truth, as `artvs sim` does (lockstep or free timing). The node itself
// is artvs::node::SimCamera (src/artvs/node/sim_camera.h), shared with the ROS 2 node; this file is its ROS 1
// transport: the parameter server, the topics, tf and the global callback queue.
#include <algorithm>
#include <cstdio>
#include <optional>
#include <string>

#include <geometry_msgs/TransformStamped.h>
#include <geometry_msgs/TwistStamped.h>
#include <ros/callback_queue.h>
#include <ros/ros.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <std_msgs/Float64.h>
#include <std_msgs/String.h>
#include <tf2_ros/transform_broadcaster.h>
#include <nlohmann/json.hpp>

#include "artvs/node/sim_camera.h"
#include "ros_io.h"

namespace {

using artvs::node::ParamLookup;
using artvs::node::StampNs;

class RosSimCamera final : public artvs::node::SimCameraTransport {
 public:
  RosSimCamera(ros::NodeHandle nh, ros::NodeHandle pnh)
      : colour_pub_(nh.advertise<sensor_msgs::Image>("color/image_raw", 1)),
        depth_pub_(nh.advertise<sensor_msgs::Image>("depth/image_raw", 1)),
        info_pub_(nh.advertise<sensor_msgs::CameraInfo>("color/camera_info", 1)),
        desired_pub_(nh.advertise<sensor_msgs::Image>("desired/image", 1, true)),
        result_pub_(pnh.advertise<std_msgs::String>("trial_result", 1, true)) {
    // Callbacks run only inside spinFor(), that is in SimCamera::run(), after attach().
    twist_sub_ = nh.subscribe("cmd_vel", 5, &RosSimCamera::onTwist, this);
    roll_sub_ = nh.subscribe("alignment_roll", 5, &RosSimCamera::onRoll, this);
    state_sub_ = nh.subscribe("servo_state", 50, &RosSimCamera::onState, this);
    gripper_sub_ = nh.subscribe("gripper/command", 5, &RosSimCamera::onGripper, this);
  }
  void attach(artvs::node::SimCamera& camera) { camera_ = &camera; }

  void publishFrame(const artvs::node::ImageMessage& colour, const artvs::node::ImageMessage& depth,
                    const artvs::node::CameraInfoMessage& info, const artvs::Pose& wMc,
                    const std::string& world_frame) override {
    geometry_msgs::TransformStamped tf;
    tf.header.stamp = artvs::ros_io::rosTime(colour.header.stamp_ns);
    tf.header.frame_id = world_frame;
    tf.child_frame_id = colour.header.frame_id;
    const Eigen::Quaterniond q(wMc.rotation());
    tf.transform.translation.x = wMc.translation().x();
    tf.transform.translation.y = wMc.translation().y();
    tf.transform.translation.z = wMc.translation().z();
    tf.transform.rotation.x = q.x();
    tf.transform.rotation.y = q.y();
    tf.transform.rotation.z = q.z();
    tf.transform.rotation.w = q.w();
    tf_.sendTransform(tf);
    info_pub_.publish(artvs::ros_io::cameraInfoMessage(info));
    depth_pub_.publish(artvs::ros_io::imageMessage(depth));
    colour_pub_.publish(artvs::ros_io::imageMessage(colour));
  }
  void publishDesired(const artvs::node::ImageMessage& desired) override {
    desired_pub_.publish(artvs::ros_io::imageMessage(desired));
  }
  void publishResult(const std::string& json) override {
    std_msgs::String s;
    s.data = json;
    result_pub_.publish(s);
  }
  bool servoSubscribed() override { return colour_pub_.getNumSubscribers() > 0; }
  bool spinFor(double seconds, const std::function<bool()>& done) override {
    const double until = ros::WallTime::now().toSec() + seconds;
    do {  // one pass at least: a camera behind its rate still reads the servo
      ros::getGlobalCallbackQueue()->callAvailable(ros::WallDuration(0.002));
      if (done()) return true;
    } while (ros::ok() && ros::WallTime::now().toSec() < until);
    return done();
  }
  bool ok() override { return ros::ok(); }
  StampNs now() override { return static_cast<StampNs>(ros::Time::now().toNSec()); }
  void log(artvs::node::LogLevel level, const std::string& text) override {
    switch (level) {
      case artvs::node::LogLevel::Info: ROS_INFO("artvs_sim_camera_node: %s", text.c_str()); break;
      case artvs::node::LogLevel::Warn: ROS_WARN("artvs_sim_camera_node: %s", text.c_str()); break;
      case artvs::node::LogLevel::Error: ROS_ERROR("artvs_sim_camera_node: %s", text.c_str()); break;
    }
  }

 private:
  void onTwist(const geometry_msgs::TwistStamped::ConstPtr& m) {
    if (!camera_) return;
    artvs::node::TwistMessage t;
    t.header.stamp_ns = static_cast<StampNs>(m->header.stamp.toNSec());
    t.header.frame_id = m->header.frame_id;
    const geometry_msgs::Twist& v = m->twist;
    t.twist << v.linear.x, v.linear.y, v.linear.z, v.angular.x, v.angular.y, v.angular.z;
    camera_->onTwist(t);
  }
  void onRoll(const std_msgs::Float64::ConstPtr& m) {
    if (camera_) camera_->onRoll(m->data);
  }
  void onState(const std_msgs::String::ConstPtr& m) {
    if (camera_) camera_->onState(m->data);
  }
  void onGripper(const std_msgs::Float64::ConstPtr&) {
    if (camera_) camera_->onGripper();
  }

  artvs::node::SimCamera* camera_ = nullptr;
  ros::Publisher colour_pub_, depth_pub_, info_pub_, desired_pub_, result_pub_;
  ros::Subscriber twist_sub_, roll_sub_, state_sub_, gripper_sub_;
  tf2_ros::TransformBroadcaster tf_;
};

}  // namespace

int main(int argc, char** argv) {
  ros::init(argc, argv, "artvs_sim_camera_node");
  try {
    ros::NodeHandle nh, pnh("~");
    RosSimCamera transport(nh, pnh);
    artvs::node::SimCamera camera(artvs::ros_io::privateParams(pnh), transport);
    transport.attach(camera);
    const int rc = camera.run();
    ros::WallDuration(0.3).sleep();  // let the latched result reach its subscribers
    return rc;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "artvs_sim_camera_node: %s\n", e.what());
    return 1;
  }
}
