#pragma once
// The messages a servo node reads and writes, without a middleware: what sensor_msgs/Image, CameraInfo and
// geometry_msgs/TwistStamped hold in ROS 1 and ROS 2 alike. A transport fills them from its own message types
// (sharing the pixel buffer through `owner` when it can) and turns the results back into its own.
#include <cstdint>
#include <memory>
#include <string>

#include <opencv2/core.hpp>

#include "artvs/core/types.h"

namespace artvs::node {

using StampNs = int64_t;  // nanoseconds since the epoch (or since the simulation's start on a simulated clock)

struct Header {
  StampNs stamp_ns = 0;
  std::string frame_id;
};

// sensor_msgs/Image. `data` points at `height * step` bytes that `owner` keeps alive.
struct ImageMessage {
  Header header;
  uint32_t height = 0, width = 0;
  std::string encoding;
  bool is_bigendian = false;
  uint32_t step = 0;
  const uint8_t* data = nullptr;
  size_t size = 0;
  std::shared_ptr<const void> owner;
};

// sensor_msgs/CameraInfo: the node needs the size and K only.
struct CameraInfoMessage {
  Header header;
  uint32_t height = 0, width = 0;
  double k[9] = {0, 0, 0, 0, 0, 0, 0, 0, 0};
};

struct TwistMessage {
  Header header;
  Twist twist = Twist::Zero();  // (vx, vy, vz, wx, wy, wz)
};

// Colour image -> 8-bit BGR (bgr8, rgb8, bgra8, rgba8, mono8). bgr8 is not copied: the Mat shares the message's
// pixels (and keeps nothing alive: the caller holds `owner`). Error naming the problem otherwise.
cv::Mat colourImage(const ImageMessage& msg);
// Depth (REP 118: 16UC1 or mono16 millimetres, 32FC1 metres) -> CV_32F metres; 32FC1 is shared like bgr8.
cv::Mat depthImage(const ImageMessage& msg);
// Pinhole intrinsics from K. Error when K has no focal length or the size is missing.
CameraIntrinsics intrinsics(const CameraInfoMessage& msg);
// A Mat (CV_8UC3 bgr8, CV_8UC1 mono8, CV_32FC1 32FC1, CV_16UC1 16UC1) as an image message that owns a copy.
ImageMessage imageMessage(const cv::Mat& image, const Header& header);
// The ROS encoding name of a Mat's type, as imageMessage writes it.
std::string encodingOf(const cv::Mat& image);

}  // namespace artvs::node
