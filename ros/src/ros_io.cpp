#include "ros_io.h"

#include <algorithm>

#include <cv_bridge/cv_bridge.h>

#include "artvs/core/error.h"

namespace artvs::ros_io {

node::StampNs stampOf(const ros::Time& t) { return static_cast<node::StampNs>(t.toNSec()); }

ros::Time rosTime(node::StampNs stamp) {
  ros::Time t;
  t.fromNSec(static_cast<uint64_t>(std::max<node::StampNs>(stamp, 0)));
  return t;
}

node::ImageMessage imageView(const sensor_msgs::ImageConstPtr& msg) {
  node::ImageMessage m;
  m.header = {stampOf(msg->header.stamp), msg->header.frame_id};
  m.height = msg->height;
  m.width = msg->width;
  m.encoding = msg->encoding;
  m.is_bigendian = msg->is_bigendian != 0;
  m.step = msg->step;
  m.data = msg->data.data();
  m.size = msg->data.size();
  m.owner = std::shared_ptr<const void>(msg.get(), [keep = msg](const void*) {});  // holds the boost pointer
  return m;
}

node::CameraInfoMessage cameraInfo(const sensor_msgs::CameraInfo& msg) {
  node::CameraInfoMessage m;
  m.header = {stampOf(msg.header.stamp), msg.header.frame_id};
  m.height = msg.height;
  m.width = msg.width;
  for (int i = 0; i < 9; ++i) m.k[i] = msg.K[i];
  return m;
}

sensor_msgs::CameraInfo cameraInfoMessage(const node::CameraInfoMessage& m) {
  sensor_msgs::CameraInfo info;
  info.header = header(m.header);
  info.width = m.width;
  info.height = m.height;
  info.distortion_model = "plumb_bob";
  info.D = {0, 0, 0, 0, 0};
  std::copy(m.k, m.k + 9, info.K.begin());
  info.R = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  const double* k = m.k;
  info.P = {k[0], k[1], k[2], 0, k[3], k[4], k[5], 0, k[6], k[7], k[8], 0};
  return info;
}

std_msgs::Header header(const node::Header& h) {
  std_msgs::Header out;
  out.stamp = rosTime(h.stamp_ns);
  out.frame_id = h.frame_id;
  return out;
}

sensor_msgs::Image imageMessage(const node::ImageMessage& m) {
  sensor_msgs::Image msg;
  msg.header = header(m.header);
  msg.height = m.height;
  msg.width = m.width;
  msg.encoding = m.encoding;
  msg.is_bigendian = m.is_bigendian;
  msg.step = m.step;
  msg.data.assign(m.data, m.data + m.size);
  return msg;
}

sensor_msgs::Image imageMessage(const cv::Mat& image, const std::string& encoding, const std_msgs::Header& header) {
  sensor_msgs::Image msg;
  cv_bridge::CvImage(header, encoding, image).toImageMsg(msg);
  return msg;
}

geometry_msgs::TwistStamped twistMessage(const Twist& v, const std_msgs::Header& header) {
  geometry_msgs::TwistStamped msg;
  msg.header = header;
  msg.twist.linear.x = v[0];
  msg.twist.linear.y = v[1];
  msg.twist.linear.z = v[2];
  msg.twist.angular.x = v[3];
  msg.twist.angular.y = v[4];
  msg.twist.angular.z = v[5];
  return msg;
}

geometry_msgs::TwistStamped twistMessage(const node::TwistMessage& t) {
  return twistMessage(t.twist, header(t.header));
}

Twist twistOf(const geometry_msgs::Twist& msg) {
  Twist v;
  v << msg.linear.x, msg.linear.y, msg.linear.z, msg.angular.x, msg.angular.y, msg.angular.z;
  return v;
}

namespace {

// One parameter server value as the JSON a node parameter reads (node_params.h checks the type).
nlohmann::json jsonOf(const XmlRpc::XmlRpcValue& v) {
  switch (v.getType()) {
    case XmlRpc::XmlRpcValue::TypeInt: return static_cast<int>(v);
    case XmlRpc::XmlRpcValue::TypeDouble: return static_cast<double>(v);
    case XmlRpc::XmlRpcValue::TypeBoolean: return static_cast<bool>(v);
    case XmlRpc::XmlRpcValue::TypeString: return static_cast<std::string>(v);
    case XmlRpc::XmlRpcValue::TypeArray: {
      nlohmann::json a = nlohmann::json::array();
      for (int i = 0; i < v.size(); ++i) a.push_back(jsonOf(v[i]));
      return a;
    }
    case XmlRpc::XmlRpcValue::TypeStruct: {
      nlohmann::json o = nlohmann::json::object();
      for (const auto& [key, value] : v) o[key] = jsonOf(value);
      return o;
    }
    default: return nullptr;  // a date or binary: no node parameter is one (read as a wrong type)
  }
}

}  // namespace

node::ParamLookup privateParams(const ros::NodeHandle& private_nh) {
  return [private_nh](const std::string& name) -> std::optional<nlohmann::json> {
    XmlRpc::XmlRpcValue v;
    if (!private_nh.getParam(name, v)) return std::nullopt;
    return jsonOf(v);
  };
}

}  // namespace artvs::ros_io
