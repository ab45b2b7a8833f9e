#pragma once
// artvs_servo_node: the middleware-free servo node (src/artvs/node/servo_node.h) behind ROS 1 topics and services
// (docs/ros.md). This file only moves messages: every rule (synchronisation, threads, watchdog, faults) is there.
#include <memory>
#include <vector>

#include <ros/ros.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>

#include "artvs/node/servo_node.h"

namespace artvs::ros_nodes {

class ServoNode : public node::ServoNodeOutputs {
 public:
  ServoNode(ros::NodeHandle nh, ros::NodeHandle private_nh);
  void shutdown();  // stops the node's threads and publishes a last zero twist
  ServoNode(const ServoNode&) = delete;
  ServoNode& operator=(const ServoNode&) = delete;

  void publishTwist(const node::TwistMessage& twist) override;
  void publishState(const std::string& json) override;
  void publishRoll(double roll_rad) override;
  void publishGripper(double value) override;
  bool wantsDebugImage() override;
  void publishDebugImage(const node::ImageMessage& image) override;

 private:
  ros::NodeHandle nh_, pnh_;
  ros::Publisher cmd_pub_, state_pub_, debug_pub_, roll_pub_, gripper_pub_;
  std::vector<ros::Subscriber> subs_;
  std::vector<ros::ServiceServer> services_;
  std::unique_ptr<node::ServoNode> node_;  // last: its threads publish through the members above
};

}  // namespace artvs::ros_nodes
