#pragma once
// The thin layer between ROS 1 messages and the middleware-free node (src/artvs/node): message conversions and the
// parameter server as a node::ParamLookup. The library and the node layer know nothing of ROS.
#include <string>

#include <geometry_msgs/TwistStamped.h>
#include <ros/node_handle.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>

#include "artvs/core/types.h"
#include "artvs/node/node_messages.h"
#include "artvs/node/node_params.h"

namespace artvs::ros_io {

node::StampNs stampOf(const ros::Time& t);
ros::Time rosTime(node::StampNs stamp);

// A received image as the node's message, sharing its pixels (the message stays alive as long as the view).
node::ImageMessage imageView(const sensor_msgs::ImageConstPtr& msg);
node::CameraInfoMessage cameraInfo(const sensor_msgs::CameraInfo& msg);
// A pinhole camera without distortion (D zero, R identity, P from K), as the simulated camera publishes it.
sensor_msgs::CameraInfo cameraInfoMessage(const node::CameraInfoMessage& m);
std_msgs::Header header(const node::Header& h);
sensor_msgs::Image imageMessage(const node::ImageMessage& m);
sensor_msgs::Image imageMessage(const cv::Mat& image, const std::string& encoding, const std_msgs::Header& header);

geometry_msgs::TwistStamped twistMessage(const Twist& v, const std_msgs::Header& header);
geometry_msgs::TwistStamped twistMessage(const node::TwistMessage& t);
Twist twistOf(const geometry_msgs::Twist& msg);

// The private parameters on the parameter server (read at each lookup, so a changed parameter counts), so that
// `rosparam load configs/orb.yaml /artvs_servo_node` works.
node::ParamLookup privateParams(const ros::NodeHandle& private_nh);
using node::argumentParams;
using node::param;

}  // namespace artvs::ros_io
