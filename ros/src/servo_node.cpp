#include "servo_node.h"

#include <std_msgs/Float64.h>
#include <std_msgs/String.h>
#include <std_srvs/Trigger.h>

#include "ros_io.h"

namespace artvs::ros_nodes {

ServoNode::ServoNode(ros::NodeHandle nh, ros::NodeHandle private_nh) : nh_(nh), pnh_(private_nh) {
  const node::ParamLookup params = ros_io::privateParams(pnh_);
  const std::string gripper_topic = ros_io::param(params, "gripper/topic", "gripper/command");
  cmd_pub_ = pnh_.advertise<geometry_msgs::TwistStamped>("cmd_vel", 1);
  state_pub_ = pnh_.advertise<std_msgs::String>("state", 10, true);
  debug_pub_ = pnh_.advertise<sensor_msgs::Image>("debug_image", 1);
  roll_pub_ = pnh_.advertise<std_msgs::Float64>("alignment_roll", 1);
  gripper_pub_ = nh_.advertise<std_msgs::Float64>(gripper_topic, 1, true);
  // ros::Time::now(): the node's stamps follow /use_sim_time where it is set.
  node_ = std::make_unique<node::ServoNode>(params, *this, [] { return ros_io::stampOf(ros::Time::now()); });

  // Receipt only (the message is shared, not copied): the node synchronises and serves on its own thread.
  subs_.push_back(nh_.subscribe<sensor_msgs::Image>(
      "color/image_raw", 1, [this](const sensor_msgs::ImageConstPtr& m) { node_->onColour(ros_io::imageView(m)); }));
  subs_.push_back(nh_.subscribe<sensor_msgs::Image>(
      "depth/image_raw", 1, [this](const sensor_msgs::ImageConstPtr& m) { node_->onDepth(ros_io::imageView(m)); }));
  subs_.push_back(nh_.subscribe<sensor_msgs::CameraInfo>(
      "color/camera_info", 1,
      [this](const sensor_msgs::CameraInfoConstPtr& m) { node_->onInfo(ros_io::cameraInfo(*m)); }));
  subs_.push_back(nh_.subscribe<sensor_msgs::Image>(
      "desired/image", 1, [this](const sensor_msgs::ImageConstPtr& m) { node_->onDesired(ros_io::imageView(m)); }));
  for (const std::string& name : node::ServoNode::serviceNames())
    services_.push_back(pnh_.advertiseService<std_srvs::Trigger::Request, std_srvs::Trigger::Response>(
        name, [this, name](std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
          const node::TriggerResult r = node_->call(name);
          res.success = r.success;
          res.message = r.message;
          return true;
        }));
}

void ServoNode::shutdown() { node_->shutdown(); }

void ServoNode::publishTwist(const node::TwistMessage& twist) { cmd_pub_.publish(ros_io::twistMessage(twist)); }

void ServoNode::publishState(const std::string& json) {
  std_msgs::String s;
  s.data = json;
  state_pub_.publish(s);
}

void ServoNode::publishRoll(double roll_rad) {
  std_msgs::Float64 roll;
  roll.data = roll_rad;
  roll_pub_.publish(roll);
}

void ServoNode::publishGripper(double value) {
  std_msgs::Float64 g;
  g.data = value;
  gripper_pub_.publish(g);
}

bool ServoNode::wantsDebugImage() { return debug_pub_.getNumSubscribers() > 0; }

void ServoNode::publishDebugImage(const node::ImageMessage& image) { debug_pub_.publish(ros_io::imageMessage(image)); }

}  // namespace artvs::ros_nodes
