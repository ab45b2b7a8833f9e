#include "ros_io.h"

#include <cstdlib>
#include <map>

#include <cv_bridge/cv_bridge.h>
#include <sensor_msgs/image_encodings.h>

#include "artvs/core/error.h"
#include "artvs/live/depth_image.h"

namespace artvs::ros_io {

namespace enc = sensor_msgs::image_encodings;

cv::Mat colourImage(const sensor_msgs::Image& msg, const boost::shared_ptr<void const>& owner) {
  const std::string& e = msg.encoding;
  if (e != enc::BGR8 && e != enc::RGB8 && e != enc::BGRA8 && e != enc::RGBA8 && e != enc::MONO8)
    throw Error("colour image encoding '" + e + "' is not bgr8, rgb8, bgra8, rgba8 or mono8");
  if (msg.width == 0 || msg.height == 0 || msg.data.empty()) throw Error("colour image is empty");
  try {
    // 1440 x 1080 is 4.7 MB per frame: shared when it needs no conversion (the node's overhead budget is 3 ms).
    if (owner && e == enc::BGR8) return cv_bridge::toCvShare(msg, owner)->image;
    return cv_bridge::toCvCopy(msg, enc::BGR8)->image;
  } catch (const cv_bridge::Exception& ex) {
    throw Error(std::string("colour image: ") + ex.what());
  }
}

cv::Mat depthImage(const sensor_msgs::Image& msg, const boost::shared_ptr<void const>& owner) {
  if (msg.encoding != enc::TYPE_16UC1 && msg.encoding != enc::TYPE_32FC1 && msg.encoding != enc::MONO16)
    throw Error("depth encoding '" + msg.encoding + "' is not 16UC1 (mm) or 32FC1 (m)");
  if (msg.width == 0 || msg.height == 0 || msg.data.empty()) throw Error("depth image is empty");
  try {
    if (owner && msg.encoding == enc::TYPE_32FC1) return cv_bridge::toCvShare(msg, owner)->image;
    return depthToMetres(cv_bridge::toCvCopy(msg)->image);
  } catch (const cv_bridge::Exception& ex) {
    throw Error(std::string("depth image: ") + ex.what());
  }
}

CameraIntrinsics intrinsics(const sensor_msgs::CameraInfo& msg) {
  CameraIntrinsics k;
  k.fx = msg.K[0];
  k.fy = msg.K[4];
  k.cx = msg.K[2];
  k.cy = msg.K[5];
  k.width = static_cast<int>(msg.width);
  k.height = static_cast<int>(msg.height);
  if (!k.valid()) throw Error("camera_info has no focal length or no image size");
  return k;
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

Twist twistOf(const geometry_msgs::Twist& msg) {
  Twist v;
  v << msg.linear.x, msg.linear.y, msg.linear.z, msg.angular.x, msg.angular.y, msg.angular.z;
  return v;
}

ParamLookup privateParams(const ros::NodeHandle& private_nh) {
  return [private_nh](const std::string& name, XmlRpc::XmlRpcValue& value) { return private_nh.getParam(name, value); };
}

ParamLookup argumentParams(int argc, char** argv) {
  std::map<std::string, XmlRpc::XmlRpcValue> values;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const size_t eq = a.find(":=");
    if (a.size() < 2 || a[0] != '_' || eq == std::string::npos) continue;
    const std::string name = a.substr(1, eq - 1), text = a.substr(eq + 2);
    XmlRpc::XmlRpcValue v;
    char* end = nullptr;
    const long as_int = std::strtol(text.c_str(), &end, 10);
    if (!text.empty() && *end == '\0') {
      v = static_cast<int>(as_int);
    } else {
      const double as_double = std::strtod(text.c_str(), &end);
      if (!text.empty() && *end == '\0') v = as_double;
      else if (text == "true" || text == "false") v = text == "true";
      else v = text;
    }
    values[name] = v;
  }
  return [values](const std::string& name, XmlRpc::XmlRpcValue& value) {
    const auto it = values.find(name);
    if (it == values.end()) return false;
    value = it->second;
    return true;
  };
}

double param(const ParamLookup& lookup, const std::string& name, double fallback) {
  XmlRpc::XmlRpcValue v;
  if (!lookup(name, v)) return fallback;
  if (v.getType() == XmlRpc::XmlRpcValue::TypeDouble) return static_cast<double>(v);
  if (v.getType() == XmlRpc::XmlRpcValue::TypeInt) return static_cast<int>(v);
  throw Error("parameter ~" + name + " must be a number");
}

int param(const ParamLookup& lookup, const std::string& name, int fallback) {
  XmlRpc::XmlRpcValue v;
  if (!lookup(name, v)) return fallback;
  if (v.getType() == XmlRpc::XmlRpcValue::TypeInt) return static_cast<int>(v);
  throw Error("parameter ~" + name + " must be an integer");
}

bool param(const ParamLookup& lookup, const std::string& name, bool fallback) {
  XmlRpc::XmlRpcValue v;
  if (!lookup(name, v)) return fallback;
  if (v.getType() == XmlRpc::XmlRpcValue::TypeBoolean) return static_cast<bool>(v);
  throw Error("parameter ~" + name + " must be true or false");
}

std::string param(const ParamLookup& lookup, const std::string& name, const std::string& fallback) {
  XmlRpc::XmlRpcValue v;
  if (!lookup(name, v)) return fallback;
  if (v.getType() == XmlRpc::XmlRpcValue::TypeString) return static_cast<std::string>(v);
  throw Error("parameter ~" + name + " must be a string");
}

SimSettings settingsFromParams(const ParamLookup& lookup) {
  SimSettings settings;
  const std::string preset = param(lookup, "preset", std::string());
  if (!preset.empty()) settings = loadSimSettingsYaml(preset);
  for (const auto& [key, description] : simSettingKeys()) {
    XmlRpc::XmlRpcValue value;
    if (!lookup(key, value)) continue;
    switch (value.getType()) {
      case XmlRpc::XmlRpcValue::TypeString: settings[key] = static_cast<std::string>(value); break;
      case XmlRpc::XmlRpcValue::TypeInt: settings[key] = std::to_string(static_cast<int>(value)); break;
      case XmlRpc::XmlRpcValue::TypeDouble: settings[key] = std::to_string(static_cast<double>(value)); break;
      case XmlRpc::XmlRpcValue::TypeBoolean: settings[key] = static_cast<bool>(value) ? "true" : "false"; break;
      default: throw Error("parameter ~" + key + " must be a scalar (" + description + ")");
    }
  }
  return settings;
}

nlohmann::json stateJson(const LiveReport& r, const ros::Time& stamp) {
  nlohmann::json j = {{"stamp", stamp.toSec()},
                      {"stamp_ns", stamp.toNSec()},
                      {"state", liveStateName(r.state)},
                      {"phase", phaseName(r.phase)},
                      {"iteration", r.iteration},
                      {"matches", r.matches},
                      {"mean_px", r.mean_px},
                      {"converged", r.converged},
                      {"stop_reason", r.stop_reason},
                      {"fault", r.fault},
                      {"rotation_deg", r.rotation_deg},
                      {"align_tilt_deg", r.align_tilt_deg},
                      {"method_ms", r.method_s * 1e3},
                      {"grasp_stage", r.grasp_stage},
                      {"grasp_descent_m", r.grasp_descent_m}};
  if (!r.roi_source.empty()) {  // ROI mode
    j["roi_source"] = r.roi_source;
    j["roi"] = r.roi ? nlohmann::json{r.roi->x, r.roi->y, r.roi->width, r.roi->height} : nlohmann::json(nullptr);
  }
  return j;
}

}  // namespace artvs::ros_io
