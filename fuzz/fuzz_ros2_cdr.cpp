// libFuzzer target: ROS 2 CDR samples of every type the DDS nodes read, through Cyclone's validating deserialiser
// (ros2/src/cdr.h) and, for the ones that decode, on into the node's messages (images through imageView and
// colourImage / depthImage, camera info through intrinsics): bad values must be artvs::Errors, never a crash.
// The first byte picks the type, the rest is the sample with its 4-byte encapsulation header.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "artvs/core/error.h"
#include "artvs/node/node_messages.h"
#include "cdr.h"
#include "ros2_convert.h"
#include "ros2_services.h"

using namespace artvs;

namespace {

template <typename T>
std::shared_ptr<const T> decode(const uint8_t* data, size_t size, const dds_topic_descriptor_t& desc) {
  return std::static_pointer_cast<const T>(dds::deserialize(data, size, desc));
}

volatile size_t g_sink;  // keeps the reads of decoded fields

void image(const uint8_t* data, size_t size) {
  const auto msg = decode<ros2::Image>(data, size, sensor_msgs_msg_dds__Image__desc);
  if (!msg) return;
  const node::ImageMessage view = ros2::imageView(msg);
  try {
    const cv::Mat m = node::colourImage(view);
    if (!m.empty()) g_sink = g_sink + m.at<uint8_t>(m.rows - 1, m.cols * m.channels() - 1);
  } catch (const Error&) {
  }
  try {
    const cv::Mat m = node::depthImage(view);
    if (!m.empty()) g_sink = g_sink + static_cast<size_t>(std::isnan(m.at<float>(m.rows - 1, m.cols - 1)));
  } catch (const Error&) {
  }
}

void cameraInfo(const uint8_t* data, size_t size) {
  const auto msg = decode<ros2::CameraInfo>(data, size, sensor_msgs_msg_dds__CameraInfo__desc);
  if (!msg) return;
  try {
    g_sink = g_sink + static_cast<size_t>(node::intrinsics(ros2::cameraInfo(*msg)).width);
  } catch (const Error&) {
  }
  for (uint32_t i = 0; i < msg->d._length; ++i) g_sink = g_sink + static_cast<size_t>(msg->d._buffer[i] > 0);
  g_sink = g_sink + std::strlen(msg->distortion_model) + std::strlen(msg->header.frame_id);
}

void participantInfo(const uint8_t* data, size_t size) {
  const auto msg = decode<rmw_dds_common_msg_dds__ParticipantEntitiesInfo_>(
      data, size, rmw_dds_common_msg_dds__ParticipantEntitiesInfo__desc);
  if (!msg) return;
  for (uint32_t i = 0; i < msg->node_entities_info_seq._length; ++i) {
    const auto& n = msg->node_entities_info_seq._buffer[i];
    g_sink = g_sink + std::strlen(n.node_namespace) + std::strlen(n.node_name) + n.writer_gid_seq._length +
             n.reader_gid_seq._length;
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  const uint8_t which = data[0] % 7;
  ++data;
  --size;
  switch (which) {
    case 0: image(data, size); break;
    case 1: cameraInfo(data, size); break;
    case 2:
      if (const auto t = decode<ros2::TwistStamped>(data, size, geometry_msgs_msg_dds__TwistStamped__desc))
        g_sink = g_sink + static_cast<size_t>(ros2::twistOf(*t).twist.norm() > 1) + std::strlen(t->header.frame_id);
      break;
    case 3:
      if (const auto s = decode<ros2::String>(data, size, std_msgs_msg_dds__String__desc))
        g_sink = std::strlen(s->data);
      break;
    case 4:
      if (const auto f = decode<ros2::Float64>(data, size, std_msgs_msg_dds__Float64__desc))
        g_sink = static_cast<size_t>(f->data > 0);
      break;
    case 5:
      if (const auto r =
              decode<std_srvs_srv_dds__Trigger_Request_>(data, size, std_srvs_srv_dds__Trigger_Request__desc))
        g_sink = static_cast<size_t>(r->guid_ + static_cast<uint64_t>(r->seq_));
      break;
    case 6: participantInfo(data, size); break;
  }
  return 0;
}
