#pragma once
// ROS 2 message structs (idlc's C types) <-> the node layer's messages. Writers borrow the node's buffers: nothing
// is copied before Cyclone serialises.
#include <memory>
#include <string>

#include "artvs/node/node_messages.h"
#include "ros2_messages.h"

namespace artvs::ros2 {

using Time = builtin_interfaces_msg_dds__Time_;
using Header = std_msgs_msg_dds__Header_;
using Image = sensor_msgs_msg_dds__Image_;
using CameraInfo = sensor_msgs_msg_dds__CameraInfo_;
using TwistStamped = geometry_msgs_msg_dds__TwistStamped_;
using String = std_msgs_msg_dds__String_;
using Float64 = std_msgs_msg_dds__Float64_;
using TFMessage = tf2_msgs_msg_dds__TFMessage_;

node::StampNs stampOf(const Time& t);
Time timeOf(node::StampNs stamp);

// A received image as the node's message; the sample stays alive as long as the message's owner.
node::ImageMessage imageView(std::shared_ptr<const Image> msg);
node::CameraInfoMessage cameraInfo(const CameraInfo& msg);
node::TwistMessage twistOf(const TwistStamped& msg);

// Structs that point into `m` / `frame_id` (which must outlive the write).
Image imageStruct(const node::ImageMessage& m);
TwistStamped twistStruct(const node::TwistMessage& t);
Image imageStruct(const node::ImageMessage&& m) = delete;  // the struct would point into a dead temporary
TwistStamped twistStruct(const node::TwistMessage&& t) = delete;
// Camera info for intrinsics k at an image size; d, r, p as a pinhole camera without distortion gives them.
struct CameraInfoStorage {
  std::string frame_id, model = "plumb_bob";
  double d[5] = {0, 0, 0, 0, 0};
  CameraInfo msg{};
};
void fillCameraInfo(const node::CameraInfoMessage& m, CameraInfoStorage& out);

}  // namespace artvs::ros2
