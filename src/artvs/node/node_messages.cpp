#include "artvs/node/node_messages.h"

#include <cstring>

#include <opencv2/imgproc.hpp>

#include "artvs/core/error.h"
#include "artvs/live/depth_image.h"

namespace artvs::node {

namespace {

// The message's pixels as a Mat of `type`, after checking that the buffer holds them (a peer's sizes are input).
cv::Mat view(const ImageMessage& msg, int type, const char* what) {
  if (msg.width == 0 || msg.height == 0 || msg.data == nullptr || msg.size == 0)
    throw Error(std::string(what) + " is empty");
  const size_t row = static_cast<size_t>(msg.width) * CV_ELEM_SIZE(type);
  if (msg.step < row)
    throw Error(std::string(what) + ": step " + std::to_string(msg.step) + " is shorter than a row of " +
                std::to_string(msg.width) + " " + msg.encoding + " pixels");
  if (msg.size / msg.step < msg.height)
    throw Error(std::string(what) + ": " + std::to_string(msg.size) + " bytes hold fewer than " +
                std::to_string(msg.height) + " rows of " + std::to_string(msg.step));
  if (msg.is_bigendian && CV_ELEM_SIZE1(type) > 1) throw Error(std::string(what) + " is big-endian");
  if (CV_ELEM_SIZE1(type) > 1 &&
      (reinterpret_cast<uintptr_t>(msg.data) % CV_ELEM_SIZE1(type) != 0 || msg.step % CV_ELEM_SIZE1(type) != 0)) {
    // Unaligned rows (only a peer's byte layout causes them; cv::Mat cannot view them): copied row by row once.
    cv::Mat out(static_cast<int>(msg.height), static_cast<int>(msg.width), type);
    for (int r = 0; r < out.rows; ++r) std::memcpy(out.ptr(r), msg.data + static_cast<size_t>(r) * msg.step, row);
    return out;
  }
  return cv::Mat(static_cast<int>(msg.height), static_cast<int>(msg.width), type, const_cast<uint8_t*>(msg.data),
                 msg.step);
}

}  // namespace

cv::Mat colourImage(const ImageMessage& msg) {
  const std::string& e = msg.encoding;
  cv::Mat out;
  if (e == "bgr8") return view(msg, CV_8UC3, "colour image");
  if (e == "rgb8") cv::cvtColor(view(msg, CV_8UC3, "colour image"), out, cv::COLOR_RGB2BGR);
  else if (e == "bgra8") cv::cvtColor(view(msg, CV_8UC4, "colour image"), out, cv::COLOR_BGRA2BGR);
  else if (e == "rgba8") cv::cvtColor(view(msg, CV_8UC4, "colour image"), out, cv::COLOR_RGBA2BGR);
  else if (e == "mono8") cv::cvtColor(view(msg, CV_8UC1, "colour image"), out, cv::COLOR_GRAY2BGR);
  else throw Error("colour image encoding '" + e + "' is not bgr8, rgb8, bgra8, rgba8 or mono8");
  return out;
}

cv::Mat depthImage(const ImageMessage& msg) {
  if (msg.encoding == "32FC1") return view(msg, CV_32FC1, "depth image");
  if (msg.encoding == "16UC1" || msg.encoding == "mono16") return depthToMetres(view(msg, CV_16UC1, "depth image"));
  throw Error("depth encoding '" + msg.encoding + "' is not 16UC1 (mm) or 32FC1 (m)");
}

CameraIntrinsics intrinsics(const CameraInfoMessage& msg) {
  CameraIntrinsics k;
  k.fx = msg.k[0];
  k.fy = msg.k[4];
  k.cx = msg.k[2];
  k.cy = msg.k[5];
  k.width = static_cast<int>(msg.width);
  k.height = static_cast<int>(msg.height);
  if (!k.valid()) throw Error("camera_info has no focal length or no image size");
  return k;
}

std::string encodingOf(const cv::Mat& image) {
  switch (image.type()) {
    case CV_8UC3: return "bgr8";
    case CV_8UC1: return "mono8";
    case CV_32FC1: return "32FC1";
    case CV_16UC1: return "16UC1";
    default: throw Error("no image encoding for OpenCV type " + std::to_string(image.type()));
  }
}

ImageMessage imageMessage(const cv::Mat& image, const Header& header) {
  ImageMessage m;
  m.header = header;
  m.encoding = encodingOf(image);
  m.height = static_cast<uint32_t>(image.rows);
  m.width = static_cast<uint32_t>(image.cols);
  m.step = static_cast<uint32_t>(image.cols * image.elemSize());
  auto pixels = std::make_shared<cv::Mat>(image.clone());  // continuous, owned by the message
  m.data = pixels->data;
  m.size = pixels->total() * pixels->elemSize();
  m.owner = pixels;
  return m;
}

}  // namespace artvs::node
