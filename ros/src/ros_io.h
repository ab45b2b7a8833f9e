#pragma once
// The thin layer between ROS 1 messages and the library's types (cv::Mat, Eigen, artvs settings). Everything a ROS 2
// adapter would rewrite is here and in the node files; the library knows nothing of ROS.
#include <functional>
#include <string>

#include <geometry_msgs/TwistStamped.h>
#include <ros/node_handle.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <nlohmann/json.hpp>

#include "artvs/benchmark/sim_settings.h"
#include "artvs/core/types.h"
#include "artvs/live/live_servo.h"

namespace artvs::ros_io {

// Colour image -> 8-bit BGR (bgr8, rgb8, bgra8, rgba8, mono8 are accepted). Error naming the encoding otherwise.
// With `owner` (the message's shared pointer) a bgr8 image is not copied: the Mat points into the message, which
// the caller keeps alive as long as the Mat.
cv::Mat colourImage(const sensor_msgs::Image& msg, const boost::shared_ptr<void const>& owner = {});
// Depth image (REP 118: 16UC1 millimetres or 32FC1 metres) -> CV_32F metres. Error naming the encoding otherwise.
// With `owner`, 32FC1 is not copied (as above).
cv::Mat depthImage(const sensor_msgs::Image& msg, const boost::shared_ptr<void const>& owner = {});
// Pinhole intrinsics from K (the rectified image's P would differ only for a rectified stereo pair). Error when K
// is zero or the size is missing.
CameraIntrinsics intrinsics(const sensor_msgs::CameraInfo& msg);

sensor_msgs::Image imageMessage(const cv::Mat& image, const std::string& encoding, const std_msgs::Header& header);

geometry_msgs::TwistStamped twistMessage(const Twist& v, const std_msgs::Header& header);
Twist twistOf(const geometry_msgs::Twist& msg);

// The preset keys (artvs sim --config, configs/*.yaml) a node was given: the YAML file named by ~preset first, then
// every private parameter whose name is a preset key, so `rosparam load configs/orb.yaml /artvs_servo_node` works.
using ParamLookup = std::function<bool(const std::string& name, XmlRpc::XmlRpcValue& value)>;
SimSettings settingsFromParams(const ParamLookup& param);
ParamLookup privateParams(const ros::NodeHandle& private_nh);
// `_name:=value` arguments (rosrun's private-parameter syntax) as parameters, for a node run without a master.
ParamLookup argumentParams(int argc, char** argv);

// Typed parameters with defaults; Error naming the parameter when its type is wrong.
double param(const ParamLookup& lookup, const std::string& name, double fallback);
int param(const ParamLookup& lookup, const std::string& name, int fallback);
bool param(const ParamLookup& lookup, const std::string& name, bool fallback);
std::string param(const ParamLookup& lookup, const std::string& name, const std::string& fallback);

// The state topic's JSON (std_msgs/String): phase, iteration, matches, mean pixel error, converged, stop reason,
// fault and the frame's stamp; no custom message types, so no message generation step is needed.
nlohmann::json stateJson(const LiveReport& report, const ros::Time& stamp);

}  // namespace artvs::ros_io
