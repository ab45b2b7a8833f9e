#include "artvs/node/servo_core.h"

#include <chrono>

#include <spdlog/spdlog.h>
#include <opencv2/imgcodecs.hpp>

#include "artvs/benchmark/sim_runner.h"
#include "artvs/core/error.h"
#include "artvs/core/timer.h"
#include "artvs/live/depth_image.h"
#include "artvs/roi/external_detector.h"
#include "artvs/servoing/method_factory.h"

namespace artvs::node {

namespace {

LiveServoConfig liveConfig(const ParamLookup& p, const SimRunConfig& sim) {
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
  // The multi-rate loop (docs/camera-rate.md): the same settings as artvs sim's (loop, track_min_points,
  // track_fb_error); the live loop needs no camera clock, its frames bring their own times.
  c.loop = sim.trial.loop == TrialConfig::Loop::MultiRate ? LiveLoop::MultiRate : LiveLoop::Synchronous;
  c.tracking = sim.trial.tracking;
  c.max_feature_age_s = param(p, "max_feature_age", c.max_feature_age_s);
  c.seed = sim.indices.empty() ? sim.seed : methodSeed(sim.seed, sim.indices.front());
  return c;
}

double seconds(StampNs ns) { return static_cast<double>(ns) * 1e-9; }

}  // namespace

StampNs systemNow() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

nlohmann::json stateJson(const LiveReport& r, StampNs stamp) {
  nlohmann::json j = {{"stamp", seconds(stamp)},
                      {"stamp_ns", stamp},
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
  if (r.multirate) {  // the age of the features behind this command, and the refreshes so far
    j["feature_age_s"] = r.feature_age_s;
    j["refreshes"] = r.refreshes;
  }
  if (!r.roi_source.empty()) {  // ROI mode
    j["roi_source"] = r.roi_source;
    j["roi"] = r.roi ? nlohmann::json{r.roi->x, r.roi->y, r.roi->width, r.roi->height} : nlohmann::json(nullptr);
  }
  return j;
}

ServoCore::ServoCore(const ParamLookup& p, Clock now) : now_(std::move(now)) {
  SimSettings settings = settingsFromParams(p);
  if (!settings.count("method")) settings["method"] = "artvs";  // the paper's method on the built-in backbone
  // artvs sim's multi-rate loop needs its camera clock; a live camera is one (the frames bring their own times).
  if (settings.count("loop") && settings["loop"] == "multirate" && !settings.count("clock"))
    settings["clock"] = "camera";
  // ROI mode (docs/ros.md): the desired image's target from a box, a mask or a detector process; giving one turns
  // the mode on.
  const std::string roi_box = param(p, "roi_box", ""), roi_mask = param(p, "roi_mask", ""),
                    detect_with = param(p, "roi_detect_with", "");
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
    roi_source_.prompt = param(p, "roi_prompt", "");
    if (!roi_source_.given()) throw Error("the ROI mode (~roi) needs ~roi_box, ~roi_mask or ~roi_detect_with");
    roi_tracker_ = parseTrackerKind(sim.roi_tracker);
    roi_tracking_.prompt = roi_source_.prompt;
    roi_tracking_.cached_frames = param(p, "roi_cached_frames", roi_tracking_.cached_frames);
    roi_mode_ = true;
    if (sim.trial.loop == TrialConfig::Loop::MultiRate)
      throw Error("the multi-rate loop (~loop multirate) does not run the ROI mode yet");
  }
  servo_ = std::make_unique<LiveServo>(MethodFactory(sim.method).make(), liveConfig(p, sim));
  autostart_ = param(p, "autostart", false);
  max_stamp_age_ = param(p, "max_stamp_age", 0.0);
  const std::string desired = param(p, "desired_image", "");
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
    spdlog::info("artvs servo node: ROI target [{:.1f}, {:.1f}, {:.1f}, {:.1f}] in the desired image, tracked by {}",
                 target.box.x, target.box.y, target.box.width, target.box.height, trackerName(roi_tracker_));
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

void ServoCore::setDesired(const ImageMessage& image) {
  if (image.size == 0 || image.width == 0 || image.height == 0) throw Error("empty_desired_image");
  setDesired(colourImage(image).clone());  // the message's buffer does not outlive the call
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

nlohmann::json ServoCore::stateJson(StampNs stamp) const {
  nlohmann::json j = node::stateJson(servo_->report(), stamp);
  j["has_desired"] = servo_->hasDesired();
  j["method"] = servo_->method().name();
  return j;
}

FrameResult ServoCore::fault(const std::string& reason, StampNs stamp, const std::string& frame_id) {
  const LiveOutput out = servo_->fault(reason, seconds(stamp));
  FrameResult r;
  r.twist = TwistMessage{Header{stamp, frame_id}, out.command};
  r.state = stateJson(stamp);
  return r;
}

FrameResult ServoCore::process(const ImageMessage& colour, const ImageMessage& depth, const CameraInfoMessage& info) {
  const StampNs stamp = colour.header.stamp_ns;
  const std::string& frame_id = colour.header.frame_id;
  // A frame not newer than the last one served (a resend, or out of order) is never servoed on twice.
  if (have_last_stamp_ && stamp <= last_stamp_) return {};
  if (max_stamp_age_ > 0 && seconds(now_() - stamp) > max_stamp_age_) return fault("stale_frame", stamp, frame_id);
  Stopwatch sw;
  cv::Mat image, depth_m;
  CameraIntrinsics camera;
  try {
    image = colourImage(colour);
  } catch (const Error& e) {
    return fault(std::string("bad_image: ") + e.what(), stamp, frame_id);
  }
  try {
    depth_m = depthImage(depth);
  } catch (const Error& e) {
    return fault(std::string("bad_depth: ") + e.what(), stamp, frame_id);
  }
  try {
    camera = intrinsics(info);
  } catch (const Error& e) {
    return fault(std::string("bad_camera_info: ") + e.what(), stamp, frame_id);
  }
  if (const std::string problem = frameProblem(image, depth_m, camera); !problem.empty())
    return fault(problem, stamp, frame_id);
  last_image_ = image;
  last_depth_ = depth_m;
  last_colour_ = colour.owner;
  last_depth_owner_ = depth.owner;
  if (!servo_->hasDesired()) return fault("no_desired_image", stamp, frame_id);
  const double convert_s = sw.seconds();
  if (autostart_ && !started_once_) start();
  last_stamp_ = stamp;
  have_last_stamp_ = true;
  LiveOutput out = servo_->step(Frame{image, depth_m, std::nullopt}, camera, seconds(stamp));
  FrameResult r;
  if (out.has_command) r.twist = TwistMessage{Header{stamp, frame_id}, out.command};
  r.alignment_roll_rad = out.alignment_roll_rad;
  r.close_gripper = out.close_gripper;
  r.state = stateJson(stamp);
  r.state["convert_ms"] = convert_s * 1e3;
  r.matches = std::move(out.matches);
  r.image = image;
  return r;
}

}  // namespace artvs::node
