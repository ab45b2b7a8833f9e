#include "servo_node.h"

#include <cstdio>
#include <fstream>

#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <std_msgs/Float64.h>
#include <std_msgs/String.h>
#include <opencv2/imgcodecs.hpp>

#include "artvs/benchmark/sim_runner.h"
#include "artvs/core/error.h"
#include "artvs/core/timer.h"
#include "artvs/live/depth_image.h"
#include "artvs/live/match_overlay.h"
#include "artvs/roi/external_detector.h"
#include "artvs/servoing/method_factory.h"

namespace artvs::ros_nodes {

using ros_io::param;

namespace {

LiveServoConfig liveConfig(const ros_io::ParamLookup& p, const SimRunConfig& sim) {
  LiveServoConfig c;
  c.ibvs = sim.trial.ibvs;
  c.ibvs.ema_alpha = param(p, "ema_alpha", c.ibvs.ema_alpha);
  c.max_iterations = sim.trial.max_iterations;
  c.stop = sim.trial.stopRules();
  c.stop.early_stop_after = param(p, "stop/early_stop_after", c.stop.early_stop_after);
  c.stop.pixel_settled_iterations = param(p, "stop/pixel_settled_iterations", c.stop.pixel_settled_iterations);
  c.stop.pixel_settled_px = param(p, "stop/pixel_settled_px", c.stop.pixel_settled_px);
  c.stop.velocity_settled_iterations = param(p, "stop/velocity_settled_iterations", c.stop.velocity_settled_iterations);
  c.stop.velocity_settled = param(p, "stop/velocity_settled", c.stop.velocity_settled);
  c.stop.max_consecutive_failures = param(p, "stop/max_consecutive_failures", c.stop.max_consecutive_failures);
  c.limits.max_linear = param(p, "limits/max_linear", c.limits.max_linear);
  c.limits.max_angular = param(p, "limits/max_angular", c.limits.max_angular);
  c.limits.ramp_in_s = param(p, "limits/ramp_in_s", c.limits.ramp_in_s);
  c.rotation_alignment = param(p, "rotation_alignment", sim.trial.rotation_alignment);
  c.external_alignment = param(p, "external_alignment", c.external_alignment);
  c.roll_speed = param(p, "roll_speed", c.roll_speed);
  c.nominal_period = param(p, "nominal_period", c.nominal_period);
  c.grasp.enabled = param(p, "grasp/enabled", c.grasp.enabled);
  c.grasp.offset = param(p, "grasp/offset", c.grasp.offset);
  c.grasp.speed = param(p, "grasp/speed", c.grasp.speed);
  c.grasp.max_descent = param(p, "grasp/max_descent", c.grasp.max_descent);
  c.grasp.close_wait_s = param(p, "grasp/close_wait_s", c.grasp.close_wait_s);
  c.grasp.lift = param(p, "grasp/lift", c.grasp.lift);
  c.grasp.nominal_period = c.nominal_period;
  // A benchmark trial's method seed when `index` names one (the pose index of artvs sim), so that a ROS run and
  // `artvs sim --index I --seed S` sample the same correspondences; otherwise the run seed itself.
  c.seed = sim.indices.empty() ? sim.seed : methodSeed(sim.seed, sim.indices.front());
  return c;
}

}  // namespace

ServoCore::ServoCore(const ros_io::ParamLookup& p) {
  SimSettings settings = ros_io::settingsFromParams(p);
  if (!settings.count("method")) settings["method"] = "artvs";  // the paper's method on the built-in backbone
  // ROI mode (docs/ros.md): the desired image's target from a box, a mask or a detector process; giving one turns
  // the mode on.
  const std::string roi_box = param(p, "roi_box", std::string()), roi_mask = param(p, "roi_mask", std::string()),
                    detect_with = param(p, "roi_detect_with", std::string());
  if (!roi_box.empty() || !roi_mask.empty() || !detect_with.empty()) settings["roi"] = "true";
  const SimRunConfig sim = simRunConfigFrom(settings);
  validate(sim.method);
  if (sim.method.vit.roi) {
    if (sim.method.method != "artvs" && sim.method.method != "vitvs")
      throw Error("the ROI mode needs ~method artvs or vitvs, got '" + sim.method.method + "'");
    if (!roi_box.empty()) roi_source_.box = parseBox(roi_box, "~roi_box");
    if (!roi_mask.empty()) {
      roi_source_.mask = cv::imread(roi_mask, cv::IMREAD_GRAYSCALE);
      if (roi_source_.mask.empty()) throw Error("cannot read the ROI mask '" + roi_mask + "' (~roi_mask)");
    }
    if (!detect_with.empty()) {
      ExternalDetectorParams dp;
      dp.argv = splitCommand(detect_with);
      // Started here, on the node's main thread, which lives as long as the detector (its parent-death signal).
      roi_source_.detector = std::make_shared<ExternalDetector>(dp);
    }
    roi_source_.prompt = param(p, "roi_prompt", std::string());
    if (!roi_source_.given()) throw Error("the ROI mode (~roi) needs ~roi_box, ~roi_mask or ~roi_detect_with");
    roi_tracker_ = parseTrackerKind(sim.roi_tracker);
    roi_tracking_.prompt = roi_source_.prompt;
    roi_tracking_.cached_frames = param(p, "roi_cached_frames", roi_tracking_.cached_frames);
    roi_mode_ = true;
  }
  servo_ = std::make_unique<LiveServo>(MethodFactory(sim.method).make(), liveConfig(p, sim));
  autostart_ = param(p, "autostart", false);
  max_stamp_age_ = param(p, "max_stamp_age", 0.0);
  const std::string desired = param(p, "desired_image", std::string());
  if (!desired.empty()) setDesiredFromFile(desired);
}

void ServoCore::setDesired(const cv::Mat& image, const cv::Mat& depth) {
  if (image.empty()) throw Error("empty_desired_image");
  Frame desired(image, depth);
  std::unique_ptr<RoiTracking> tracking;
  if (roi_mode_) {  // found before anything changes: a refused desired image leaves the last one in place
    const DesiredTarget target = findDesiredTarget(image, roi_source_);
    desired.roi = target.box;
    desired.roi_mask = target.mask;
    tracking = makeRoiTracking(target, roi_tracker_, roi_tracking_);
    ROS_INFO("artvs_servo_node: ROI target [%.1f, %.1f, %.1f, %.1f] in the desired image, tracked by %s", target.box.x,
             target.box.y, target.box.width, target.box.height, trackerName(roi_tracker_));
  }
  servo_->setDesired(desired);
  servo_->setRoiTracking(std::move(tracking));
  desired_image_ = image;
  started_once_ = false;
}

void ServoCore::setDesiredFromFile(const std::string& path) {
  const cv::Mat image = cv::imread(path, cv::IMREAD_COLOR);
  if (image.empty()) throw Error("cannot read the desired image '" + path + "'");
  setDesired(image);
}

void ServoCore::setDesired(const sensor_msgs::Image& image) {
  if (image.data.empty() || image.width == 0 || image.height == 0) throw Error("empty_desired_image");
  setDesired(ros_io::colourImage(image));
}

void ServoCore::captureDesired() {
  if (last_image_.empty()) throw Error("no frame received yet");
  setDesired(last_image_.clone(), last_depth_.clone());
}

void ServoCore::start() {
  servo_->start();
  started_once_ = true;
}

void ServoCore::stop(const std::string& reason) { servo_->stop(reason); }

void ServoCore::reset() {
  servo_->reset();
  started_once_ = false;
}

nlohmann::json ServoCore::stateJson(const ros::Time& stamp) const {
  nlohmann::json j = ros_io::stateJson(servo_->report(), stamp);
  j["has_desired"] = servo_->hasDesired();
  j["method"] = servo_->method().name();
  return j;
}

FrameResult ServoCore::fault(const std::string& reason, const ros::Time& stamp, const std::string& frame_id) {
  const LiveOutput out = servo_->fault(reason, stamp.toSec());
  FrameResult r;
  std_msgs::Header header;
  header.stamp = stamp;
  header.frame_id = frame_id;
  r.twist = ros_io::twistMessage(out.command, header);
  r.state = stateJson(stamp);
  return r;
}

FrameResult ServoCore::process(const sensor_msgs::ImageConstPtr& colour_msg,
                               const sensor_msgs::ImageConstPtr& depth_msg,
                               const sensor_msgs::CameraInfoConstPtr& info_msg) {
  const sensor_msgs::Image& colour = *colour_msg;
  const ros::Time stamp = colour.header.stamp;
  const std::string& frame_id = colour.header.frame_id;
  // A frame not newer than the last one served (a resend, or out of order) is never servoed on twice.
  if (!last_stamp_.isZero() && stamp <= last_stamp_) return {};
  if (max_stamp_age_ > 0 && (ros::Time::now() - stamp).toSec() > max_stamp_age_)
    return fault("stale_frame", stamp, frame_id);
  Stopwatch sw;
  cv::Mat image, depth_m;
  CameraIntrinsics camera;
  try {
    image = ros_io::colourImage(colour, colour_msg);
  } catch (const Error& e) {
    return fault(std::string("bad_image: ") + e.what(), stamp, frame_id);
  }
  try {
    depth_m = ros_io::depthImage(*depth_msg, depth_msg);
  } catch (const Error& e) {
    return fault(std::string("bad_depth: ") + e.what(), stamp, frame_id);
  }
  try {
    camera = ros_io::intrinsics(*info_msg);
  } catch (const Error& e) {
    return fault(std::string("bad_camera_info: ") + e.what(), stamp, frame_id);
  }
  if (const std::string problem = frameProblem(image, depth_m, camera); !problem.empty())
    return fault(problem, stamp, frame_id);
  last_image_ = image;
  last_depth_ = depth_m;
  last_colour_ = colour_msg;
  last_depth_msg_ = depth_msg;
  if (!servo_->hasDesired()) return fault("no_desired_image", stamp, frame_id);
  const double convert_s = sw.seconds();
  if (autostart_ && !started_once_) start();
  last_stamp_ = stamp;
  LiveOutput out = servo_->step(Frame{image, depth_m, std::nullopt}, camera, stamp.toSec());
  FrameResult r;
  if (out.has_command) {
    std_msgs::Header header;
    header.stamp = stamp;
    header.frame_id = frame_id;
    r.twist = ros_io::twistMessage(out.command, header);
  }
  r.alignment_roll_rad = out.alignment_roll_rad;
  r.close_gripper = out.close_gripper;
  r.state = stateJson(stamp);
  r.state["convert_ms"] = convert_s * 1e3;
  r.matches = std::move(out.matches);
  r.image = image;
  return r;
}

ServoNode::ServoNode(ros::NodeHandle nh, ros::NodeHandle private_nh)
    : nh_(nh), pnh_(private_nh), core_(ros_io::privateParams(private_nh)), frames_nh_(nh), sync_(SyncPolicy(3)) {
  timeout_s_ = param(ros_io::privateParams(pnh_), "timeout", timeout_s_);
  if (!(timeout_s_ > 0)) throw Error("~timeout must be > 0");
  gripper_close_value_ = param(ros_io::privateParams(pnh_), "gripper/close_value", gripper_close_value_);
  const std::string gripper_topic = param(ros_io::privateParams(pnh_), "gripper/topic", std::string("gripper/command"));

  cmd_pub_ = pnh_.advertise<geometry_msgs::TwistStamped>("cmd_vel", 1);
  state_pub_ = pnh_.advertise<std_msgs::String>("state", 10, true);
  debug_pub_ = pnh_.advertise<sensor_msgs::Image>("debug_image", 1);
  roll_pub_ = pnh_.advertise<std_msgs::Float64>("alignment_roll", 1);
  gripper_pub_ = nh_.advertise<std_msgs::Float64>(gripper_topic, 1, true);

  // Receipt times for the watchdog's diagnosis, on the main queue (cheap: the message is shared, not copied).
  colour_seen_ = nh_.subscribe<sensor_msgs::Image>(
      "color/image_raw", 1, [this](const sensor_msgs::ImageConstPtr&) { colour_wall_ = ros::WallTime::now().toSec(); });
  depth_seen_ = nh_.subscribe<sensor_msgs::Image>(
      "depth/image_raw", 1, [this](const sensor_msgs::ImageConstPtr&) { depth_wall_ = ros::WallTime::now().toSec(); });
  info_seen_ = nh_.subscribe<sensor_msgs::CameraInfo>(
      "color/camera_info", 1,
      [this](const sensor_msgs::CameraInfoConstPtr&) { info_wall_ = ros::WallTime::now().toSec(); });
  desired_sub_ = nh_.subscribe<sensor_msgs::Image>("desired/image", 1, [this](const sensor_msgs::ImageConstPtr& m) {
    std::lock_guard<std::mutex> core(core_mutex_);
    FrameResult r;
    try {
      core_.setDesired(*m);
      ROS_INFO("artvs_servo_node: desired image %ux%u received", m->width, m->height);
      r.state = core_.stateJson(ros::Time::now());
    } catch (const Error& e) {
      ROS_ERROR("artvs_servo_node: desired image refused: %s", e.what());
      r = core_.fault(e.what(), ros::Time::now(), frame_id_);
    }
    running_ = core_.running();
    std::lock_guard<std::mutex> lock(publish_mutex_);
    publish(r);
  });

  const auto service = [this](const std::string& name, std::function<void()> action) {
    services_.push_back(pnh_.advertiseService<std_srvs::Trigger::Request, std_srvs::Trigger::Response>(
        name, [this, name, action](std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
          return trigger(res, action, name);
        }));
  };
  service("start", [this] { core_.start(); });
  // ~stop: the zero twist leaves now, before the method has returned; the run is stopped when it has.
  services_.push_back(pnh_.advertiseService<std_srvs::Trigger::Request, std_srvs::Trigger::Response>(
      "stop", [this](std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
        {
          std::lock_guard<std::mutex> lock(publish_mutex_);
          stopping_ = true;
        }
        raise("stopped_by_user");
        return trigger(
            res,
            [this] {
              core_.stop("stopped_by_user");
              std::lock_guard<std::mutex> lock(publish_mutex_);
              pending_fault_.clear();
              stopping_ = false;
            },
            "stop");
      }));
  service("reset", [this] { core_.reset(); });
  service("capture_desired", [this] { core_.captureDesired(); });
  service("load_desired",
          [this] { core_.setDesiredFromFile(param(ros_io::privateParams(pnh_), "desired_image", std::string())); });

  frames_nh_.setCallbackQueue(&frame_queue_);
  colour_sub_.subscribe(frames_nh_, "color/image_raw", 1);
  depth_sub_.subscribe(frames_nh_, "depth/image_raw", 1);
  info_sub_.subscribe(frames_nh_, "color/camera_info", 1);
  sync_.connectInput(colour_sub_, depth_sub_, info_sub_);
  sync_.registerCallback(&ServoNode::onFrame, this);
  watchdog_ = nh_.createWallTimer(ros::WallDuration(timeout_s_ / 5), &ServoNode::onWatchdog, this);
  worker_ = std::thread([this] {
    while (!quit_ && ros::ok()) frame_queue_.callAvailable(ros::WallDuration(0.05));
  });
}

ServoNode::~ServoNode() {
  quit_ = true;
  if (worker_.joinable()) worker_.join();
}

void ServoNode::shutdown() {
  quit_ = true;
  if (worker_.joinable()) worker_.join();
  // The last word to the robot is a zero twist.
  std::lock_guard<std::mutex> core(core_mutex_);
  const FrameResult r = core_.fault("node_shutdown", ros::Time::now(), frame_id_);
  std::lock_guard<std::mutex> lock(publish_mutex_);
  publish(r);
}

bool ServoNode::trigger(std_srvs::Trigger::Response& res, const std::function<void()>& action,
                        const std::string& what) {
  std::lock_guard<std::mutex> core(core_mutex_);
  try {
    action();
    res.success = true;
    res.message = what + ": ok";
  } catch (const std::exception& e) {
    res.success = false;
    res.message = what + ": " + e.what();
  }
  running_ = core_.running();
  FrameResult r;
  r.state = core_.stateJson(ros::Time::now());
  std::lock_guard<std::mutex> lock(publish_mutex_);
  publish(r);
  return true;
}

void ServoNode::onFrame(const sensor_msgs::ImageConstPtr& colour, const sensor_msgs::ImageConstPtr& depth,
                        const sensor_msgs::CameraInfoConstPtr& info) {
  const double entry = ros::WallTime::now().toSec();
  frame_wall_ = entry;
  std::lock_guard<std::mutex> core(core_mutex_);
  FrameResult r = core_.process(colour, depth, info);
  const double node_s = ros::WallTime::now().toSec() - entry;
  std::lock_guard<std::mutex> lock(publish_mutex_);
  if (!colour->header.frame_id.empty()) frame_id_ = colour->header.frame_id;
  if (!pending_fault_.empty() || stopping_) {
    // A stop or the watchdog spoke while the method computed (or a stop is on its way to the run): its zero is
    // out; this command must not follow it.
    r = core_.fault(stopping_ ? "stopped_by_user" : pending_fault_, colour->header.stamp, frame_id_);
    pending_fault_.clear();
  } else if (r.twist && node_s > timeout_s_) {
    // A command computed for longer than the watchdog timeout acts on a stale view of the scene: not sent.
    r = core_.fault("stale_command", colour->header.stamp, frame_id_);
  }
  running_ = core_.running();
  if (!r.state.is_null()) {
    r.state["node_ms"] = node_s * 1e3;  // from the synchronised frame to its command, the method included
    r.state["publish_ms_prev"] = last_publish_ms_;
  }
  const double before_publish = ros::WallTime::now().toSec();
  publish(r);
  last_publish_ms_ = (ros::WallTime::now().toSec() - before_publish) * 1e3;
}

void ServoNode::raise(const std::string& reason) {
  std::unique_lock<std::mutex> core(core_mutex_, std::try_to_lock);
  if (core.owns_lock()) {  // the method is not computing: the run takes the fault at once
    const FrameResult r = core_.fault(reason, ros::Time::now(), frame_id_);
    std::lock_guard<std::mutex> lock(publish_mutex_);
    publish(r);
    return;
  }
  std::lock_guard<std::mutex> lock(publish_mutex_);
  publishZeroNow(reason);
  pending_fault_ = reason;
}

void ServoNode::onWatchdog(const ros::WallTimerEvent&) {
  const double now = ros::WallTime::now().toSec();
  {
    std::lock_guard<std::mutex> lock(publish_mutex_);
    if (!running_ || now - frame_wall_ <= timeout_s_) {
      faulted_ = false;
      return;
    }
    if (faulted_) return;  // one zero twist per fault
    faulted_ = true;
  }
  std::string reason = "no_fresh_frame";
  if (now - info_wall_ > timeout_s_) reason = "no_camera_info";
  if (now - colour_wall_ > timeout_s_ || now - depth_wall_ > timeout_s_) reason = "no_fresh_frame";
  raise(reason);
}

void ServoNode::publishZeroNow(const std::string& reason) {
  std_msgs::Header h;
  h.stamp = ros::Time::now();
  h.frame_id = frame_id_;
  FrameResult r;
  r.twist = ros_io::twistMessage(Twist::Zero(), h);
  r.state = last_state_.is_null() ? nlohmann::json::object() : last_state_;
  r.state["fault"] = reason;
  r.state["stamp"] = h.stamp.toSec();
  r.state["stamp_ns"] = h.stamp.toNSec();
  publish(r);
}

void ServoNode::publish(const FrameResult& r) {
  if (r.alignment_roll_rad) {
    std_msgs::Float64 roll;
    roll.data = *r.alignment_roll_rad;
    roll_pub_.publish(roll);
  }
  if (!r.state.is_null()) {
    std_msgs::String s;
    s.data = r.state.dump();
    state_pub_.publish(s);
    last_state_ = r.state;
  }
  if (r.twist) cmd_pub_.publish(*r.twist);
  if (r.close_gripper) {
    std_msgs::Float64 g;
    g.data = gripper_close_value_;
    gripper_pub_.publish(g);
  }
  // Only a method frame has matches, and its caller holds core_mutex_: reading the desired image is safe.
  if (!r.matches.empty() && debug_pub_.getNumSubscribers() > 0 && !core_.desiredImage().empty()) {
    std_msgs::Header h;
    h.stamp = r.twist ? r.twist->header.stamp : ros::Time::now();
    h.frame_id = frame_id_;
    debug_pub_.publish(ros_io::imageMessage(drawMatchOverlay(core_.desiredImage(), r.image, r.matches), "bgr8", h));
  }
}

}  // namespace artvs::ros_nodes
