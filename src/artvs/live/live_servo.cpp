#include "artvs/live/live_servo.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>

#include "artvs/core/error.h"
#include "artvs/core/timer.h"
#include "artvs/live/depth_image.h"

namespace artvs {

const char* liveStateName(LiveState state) {
  switch (state) {
    case LiveState::Idle: return "idle";
    case LiveState::Aligning: return "aligning";
    case LiveState::Servoing: return "servoing";
    case LiveState::Converged: return "converged";
    case LiveState::Grasping: return "grasping";
    case LiveState::Done: return "done";
    case LiveState::Stopped: return "stopped";
  }
  return "?";
}

LiveServo::LiveServo(std::unique_ptr<ServoMethod> method, const LiveServoConfig& config)
    : method_(std::move(method)), config_(config), filter_(config.limits), monitor_(config.stop) {
  if (!method_) throw Error("LiveServo needs a method");
  if (config.max_iterations < 1) throw Error("max_iterations must be >= 1");
  if (!(config.roll_speed > 0) || !(config.nominal_period > 0))
    throw Error("roll_speed and nominal_period must be > 0");
  if (config.loop == LiveLoop::MultiRate) {
    if (!(config.max_feature_age_s > 0)) throw Error("max_feature_age must be > 0");
    tracker_.emplace(config.tracking);  // checks the tracking parameters
  }
  report_.multirate = config.loop == LiveLoop::MultiRate;
}

bool LiveServo::running() const {
  return pending_start_ || report_.state == LiveState::Aligning || report_.state == LiveState::Servoing ||
         report_.state == LiveState::Grasping;
}

bool LiveServo::computing() const {
  return in_flight_.valid() && in_flight_.wait_for(std::chrono::seconds(0)) != std::future_status::ready;
}

void LiveServo::setDesired(const Frame& desired) {
  if (desired.image.empty()) throw Error("the desired image is empty");
  const bool was_running = running();
  desired_ = desired;
  if (was_running) stop("desired_replaced");
}

void LiveServo::start() {
  if (!hasDesired()) throw Error("no desired image: set one before starting");
  reset();
  pending_start_ = true;
}

void LiveServo::stop(const std::string& reason) {
  pending_start_ = false;
  grasp_.reset();
  report_.state = LiveState::Stopped;
  report_.stop_reason = reason;
}

void LiveServo::reset() {
  // A computation in flight may go on (the method is not interruptible); the next run waits for it and drops it.
  pending_start_ = false;
  grasp_.reset();
  control_.reset();
  monitor_.reset();
  report_ = LiveReport{};
  report_.multirate = config_.loop == LiveLoop::MultiRate;
  ramp_pending_ = true;
  have_last_t_ = false;
  last_dt_ = last_wz_ = roll_done_ = roll_target_ = 0;
}

LiveOutput LiveServo::zero(const std::string& fault) {
  LiveOutput out;
  report_.fault = fault;
  out.report = report_;
  return out;
}

LiveOutput LiveServo::fault(const std::string& reason, double t) {
  // The robot is told zero now: the roll or grasp command of the last frame ran until t, and no longer.
  if (have_last_t_ && std::isfinite(t) && t > last_t_) {
    roll_done_ += last_wz_ * (t - last_t_);
    last_t_ = t;
  }
  last_wz_ = 0;
  if (grasp_) grasp_->halt(t);
  ramp_pending_ = true;
  return zero(reason);
}

LiveOutput LiveServo::step(const Frame& frame, const CameraIntrinsics& camera, double t) {
  if (have_last_t_) last_dt_ = t - last_t_;
  have_last_t_ = true;
  last_t_ = t;
  report_.fault.clear();
  report_.method_s = 0;
  try {
    if (pending_start_) return beginRun(frame, camera);
    switch (report_.state) {
      case LiveState::Aligning: return roll();
      case LiveState::Servoing:
        return config_.loop == LiveLoop::MultiRate ? servoMultiRate(frame, camera, t) : servo(frame, camera, t);
      case LiveState::Grasping: return grasp(t);
      default: return zero("");
    }
  } catch (const std::exception& e) {
    // A method that throws on a live frame must not take the controller down: zero twist, say why, go on.
    ramp_pending_ = true;
    return zero(std::string("method_error: ") + e.what());
  }
}

std::optional<Frame> LiveServo::withRoi(const Frame& frame, std::string& why) {
  if (!roi_) return frame;
  const RoiUpdate u = roi_->update(frame.image);
  report_.roi = u.box;
  report_.roi_source = roiSourceName(u.source);
  if (!u.box) {
    why = "roi_lost: " + u.reason;
    return std::nullopt;
  }
  Frame f = frame;  // shallow: the images are shared
  f.roi = u.box;
  return f;
}

LiveOutput LiveServo::beginRun(const Frame& frame_in, const CameraIntrinsics& camera) {
  pending_start_ = false;
  if (config_.loop == LiveLoop::MultiRate) {
    if (roi_) {
      stop("multirate_roi_unsupported");
      return zero("the multi-rate loop does not run the ROI mode yet");
    }
    drain();  // the last run's computation, if any: the method is this thread's again
    tracker_->reset();
    frame_times_.clear();
    frame_id_ = 0;
    in_flight_frame_ = -1;
  }
  // Eye-in-hand: the desired image came from this camera, so both frames carry its intrinsics unless they have their
  // own (the depth-rectified alignment needs them).
  Frame frame = frame_in;
  if (!frame.camera) frame.camera = camera;
  Frame desired = desired_;
  if (!desired.camera) desired.camera = camera;
  method_->setDesired(desired, config_.seed);
  report_.state = LiveState::Servoing;
  if (roi_) roi_->reset();
  if (!config_.rotation_alignment) return zero("");
  std::string why;
  const std::optional<Frame> tracked = withRoi(frame, why);
  if (!tracked) {
    pending_start_ = true;  // alignment compares the target crops: try again on the next frame
    return zero(why);
  }
  Stopwatch sw;
  const std::optional<RotationAlignment> a = method_->alignRotation(*tracked);
  if (roi_) roi_->reset();  // the roll moves the view: servoing detects afresh
  report_.method_s = sw.seconds();
  if (!a) return zero("");
  report_.rotation_deg = a->angle;
  report_.align_tilt_deg = a->rectified_tilt;
  // The camera rolls by -a; the shorter way round (270 -> +90).
  double target = -a->angle;
  while (target <= -180) target += 360;
  while (target > 180) target -= 360;
  roll_target_ = target * M_PI / 180.0;
  roll_done_ = 0;
  last_wz_ = 0;
  if (config_.external_alignment) {
    LiveOutput out = zero("");
    out.has_command = false;
    out.alignment_roll_rad = roll_target_;
    return out;
  }
  if (std::abs(roll_target_) <= config_.roll_tolerance_rad) return zero("");
  report_.state = LiveState::Aligning;
  return roll();
}

LiveOutput LiveServo::roll() {
  roll_done_ += last_wz_ * std::max(0.0, last_dt_);  // what the previous command rolled until this frame
  // The speed that ends the roll at the next frame assumes the last frame interval repeats.
  const double period = last_dt_ > 0 ? last_dt_ : config_.nominal_period;
  const double remaining = roll_target_ - roll_done_;
  LiveOutput out;
  if (std::abs(remaining) <= config_.roll_tolerance_rad) {
    report_.state = LiveState::Servoing;
    last_wz_ = 0;
    out.report = report_;
    return out;  // zero for this frame; servoing starts with the next one
  }
  const double speed = std::min({config_.roll_speed, config_.limits.max_angular, std::abs(remaining) / period});
  out.command[5] = std::copysign(speed, remaining);
  last_wz_ = out.command[5];
  out.report = report_;
  return out;
}

void LiveServo::controlFor(const CameraIntrinsics& camera, double t) {
  if (!control_ || camera.fx != camera_.fx || camera.fy != camera_.fy || camera.cx != camera_.cx ||
      camera.cy != camera_.cy || camera.width != camera_.width || camera.height != camera_.height) {
    control_.emplace(camera, config_.ibvs);
    camera_ = camera;
  }
  if (ramp_pending_) {
    filter_.restartRamp(t);
    ramp_pending_ = false;
  }
}

LiveOutput LiveServo::servo(const Frame& frame, const CameraIntrinsics& camera, double t) {
  controlFor(camera, t);
  Stopwatch sw;
  std::string roi_fault;
  const std::optional<Frame> tracked = withRoi(frame, roi_fault);
  MethodStep step = tracked ? method_->match(*tracked) : MethodStep{};
  report_.phase = step.phase;
  LiveOutput out = command(frame, t, step.matches, tracked.has_value(), roi_fault, true, false);
  report_.method_s = sw.seconds();
  out.report.method_s = report_.method_s;
  out.matches = std::move(step.matches);
  return out;
}

void LiveServo::drain() {
  if (!in_flight_.valid()) return;
  try {
    in_flight_.get();
  } catch (const std::exception&) {  // a failed computation of a run that is over: nothing to report
  }
}

void LiveServo::launch(const Frame& frame, int64_t id) {
  // The worker's own copy: the caller may reuse the frame's buffers for the next frame.
  Frame copy = frame;
  copy.image = frame.image.clone();
  if (!frame.depth.empty()) copy.depth = frame.depth.clone();
  in_flight_frame_ = id;
  tracker_->keepFrom(id);
  in_flight_ = std::async(std::launch::async, [this, copy = std::move(copy)] {
    Stopwatch sw;
    Refresh r;
    r.step = method_->match(copy);
    r.compute_s = sw.seconds();
    return r;
  });
}

LiveOutput LiveServo::servoMultiRate(const Frame& frame, const CameraIntrinsics& camera, double t) {
  controlFor(camera, t);
  const int64_t id = ++frame_id_;
  tracker_->addFrame(id, frame.image);
  frame_times_.emplace_back(id, t);
  // The computation in flight, when it has ended: its matches are brought forward to this frame.
  bool refreshed = false, refresh_failed = false;
  if (in_flight_.valid() && !computing()) {
    refreshed = true;
    Refresh r = in_flight_.get();  // a method error propagates: a zero command with its reason (step)
    ++report_.refreshes;
    report_.method_s = r.compute_s;
    report_.phase = r.step.phase;
    const int kept = tracker_->refresh(in_flight_frame_, r.step.matches);
    refresh_failed = kept < std::max(config_.tracking.min_points, config_.ibvs.min_points);
  }
  if (!in_flight_.valid()) launch(frame, id);  // back to back, on the newest frame
  const int64_t oldest =
      tracker_->sourceFrame() >= 0 ? std::min(tracker_->sourceFrame(), in_flight_frame_) : in_flight_frame_;
  while (!frame_times_.empty() && frame_times_.front().first < oldest) frame_times_.pop_front();

  report_.feature_age_s = -1;
  std::string why;
  if (tracker_->sourceFrame() >= 0) {
    for (const auto& [fid, ft] : frame_times_)
      if (fid == tracker_->sourceFrame()) report_.feature_age_s = t - ft;
    if (report_.feature_age_s > config_.max_feature_age_s) why = "stale_features";
  } else if (report_.refreshes == 0) {
    why = "waiting_for_features";  // the first computation has not ended yet
  }
  if (!why.empty()) {
    // A zero command, not a failure of the method: the no-matches stop counts the refreshes that failed only.
    report_.iteration += 1;
    report_.matches = 0;
    if (refreshed && monitor_.tooManyFailures(!refresh_failed)) stop("no_matches");
    else if (report_.iteration >= config_.max_iterations) stop("max_iterations");  // a stalled method as well
    return zero(why);
  }
  LiveOutput out = command(frame, t, tracker_->matches(), true, "", refreshed, refresh_failed);
  out.matches = tracker_->matches();
  return out;
}

LiveOutput LiveServo::command(const Frame& frame, double t, const Correspondences& matches, bool tracked,
                              const std::string& roi_fault, bool counts, bool failed) {
  const PointFeatures features = control_->features(matches, frame.depth);
  const IbvsOutput law = control_->update(features);
  report_.iteration += 1;
  report_.matches = static_cast<int>(matches.size());
  report_.mean_px = meanPixelError(matches);

  LiveOutput out;
  std::string why;
  if (!tracked) {
    why = roi_fault;
  } else if (law.valid) {
    out.command = filter_.apply(law.command, t, &why);
  } else {
    why = law.reason.empty() ? "too_few_points" : law.reason;
  }
  report_.fault = why;
  // Synchronous: every frame is a method result, and one without a valid command is a failure. Multi-rate: only
  // the refreshes count, and a refresh fails when too few of its points survive being brought forward.
  const bool failure = config_.loop == LiveLoop::MultiRate ? failed : !(tracked && law.valid && why.empty());
  if (counts && monitor_.tooManyFailures(!failure)) {
    stop("no_matches");
    out.command.setZero();
  } else if (const auto settled = monitor_.settled(report_.iteration, law.valid, report_.mean_px, law.command)) {
    report_.state = LiveState::Converged;
    report_.converged = true;
    report_.stop_reason = *settled;
    if (config_.grasp.enabled) {
      std::vector<Eigen::Vector2d> points;
      for (const Correspondence& m : matches) points.push_back(m.current);
      try {
        grasp_.emplace(config_.grasp, medianDepthAt(frame.depth, points));
        report_.state = LiveState::Grasping;
        report_.grasp_descent_m = grasp_->descent();
      } catch (const Error& e) {
        report_.fault = std::string("grasp_refused: ") + e.what();
      }
    }
  } else if (report_.iteration >= config_.max_iterations) {
    stop("max_iterations");
  }
  out.report = report_;
  return out;
}

LiveOutput LiveServo::grasp(double t) {
  const GraspSequence::Step s = grasp_->step(t);
  LiveOutput out;
  out.command = saturateTwist(s.command, config_.limits.max_linear, config_.limits.max_angular);
  out.close_gripper = s.close_gripper;
  report_.grasp_stage = s.stage;
  if (s.done) report_.state = LiveState::Done;
  out.report = report_;
  return out;
}

}  // namespace artvs
