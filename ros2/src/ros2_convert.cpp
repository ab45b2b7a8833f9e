#include "ros2_convert.h"

namespace artvs::ros2 {

node::StampNs stampOf(const Time& t) {
  return static_cast<node::StampNs>(t.sec) * 1000000000LL + static_cast<node::StampNs>(t.nanosec);
}

Time timeOf(node::StampNs stamp) {
  node::StampNs sec = stamp / 1000000000LL, ns = stamp % 1000000000LL;
  if (ns < 0) sec -= 1, ns += 1000000000LL;  // builtin_interfaces/Time: nanosec is always in [0, 1e9)
  return Time{static_cast<int32_t>(sec), static_cast<uint32_t>(ns)};
}

node::ImageMessage imageView(std::shared_ptr<const Image> msg) {
  node::ImageMessage m;
  m.header = {stampOf(msg->header.stamp), msg->header.frame_id ? msg->header.frame_id : ""};
  m.height = msg->height;
  m.width = msg->width;
  m.encoding = msg->encoding ? msg->encoding : "";
  m.is_bigendian = msg->is_bigendian != 0;
  m.step = msg->step;
  m.data = msg->data._buffer;
  m.size = msg->data._length;
  m.owner = std::move(msg);
  return m;
}

node::CameraInfoMessage cameraInfo(const CameraInfo& msg) {
  node::CameraInfoMessage m;
  m.header = {stampOf(msg.header.stamp), msg.header.frame_id ? msg.header.frame_id : ""};
  m.height = msg.height;
  m.width = msg.width;
  for (int i = 0; i < 9; ++i) m.k[i] = msg.k[i];
  return m;
}

node::TwistMessage twistOf(const TwistStamped& msg) {
  node::TwistMessage t;
  t.header = {stampOf(msg.header.stamp), msg.header.frame_id ? msg.header.frame_id : ""};
  const auto& v = msg.twist;
  t.twist << v.linear.x, v.linear.y, v.linear.z, v.angular.x, v.angular.y, v.angular.z;
  return t;
}

Image imageStruct(const node::ImageMessage& m) {
  Image msg{};
  msg.header.stamp = timeOf(m.header.stamp_ns);
  msg.header.frame_id = const_cast<char*>(m.header.frame_id.c_str());
  msg.height = m.height;
  msg.width = m.width;
  msg.encoding = const_cast<char*>(m.encoding.c_str());
  msg.is_bigendian = m.is_bigendian ? 1 : 0;
  msg.step = m.step;
  msg.data = {static_cast<uint32_t>(m.size), static_cast<uint32_t>(m.size), const_cast<uint8_t*>(m.data), false};
  return msg;
}

TwistStamped twistStruct(const node::TwistMessage& t) {
  TwistStamped msg{};
  msg.header.stamp = timeOf(t.header.stamp_ns);
  msg.header.frame_id = const_cast<char*>(t.header.frame_id.c_str());
  msg.twist.linear = {t.twist[0], t.twist[1], t.twist[2]};
  msg.twist.angular = {t.twist[3], t.twist[4], t.twist[5]};
  return msg;
}

void fillCameraInfo(const node::CameraInfoMessage& m, CameraInfoStorage& out) {
  out.frame_id = m.header.frame_id;
  CameraInfo& c = out.msg;
  c = CameraInfo{};
  c.header.stamp = timeOf(m.header.stamp_ns);
  c.header.frame_id = out.frame_id.data();
  c.height = m.height;
  c.width = m.width;
  c.distortion_model = out.model.data();
  c.d = {5, 5, out.d, false};
  for (int i = 0; i < 9; ++i) c.k[i] = m.k[i];
  const double r[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  const double p[12] = {m.k[0], 0, m.k[2], 0, 0, m.k[4], m.k[5], 0, 0, 0, 1, 0};
  for (int i = 0; i < 9; ++i) c.r[i] = r[i];
  for (int i = 0; i < 12; ++i) c.p[i] = p[i];
}

}  // namespace artvs::ros2
