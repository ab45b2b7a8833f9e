#include "artvs/node/sim_camera.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>

#include "artvs/core/error.h"
#include "artvs/core/geometry.h"
#include "artvs/simulation/trial.h"

namespace artvs::node {

namespace {

constexpr double kMinSpin = 5e-3;  // s: the shortest wait for callbacks between two free-running frames

// Wall time for durations (the answer's delay, the twist's age, the run's length): steady, whatever the clock does.
double wallSeconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// Simulated seconds as ros::Duration(seconds) holds them (whole seconds, then the fraction rounded to the
// nanosecond): the lock-step stamps are the ROS 1 node's to the nanosecond.
StampNs durationNs(double seconds) {
  const double whole = std::floor(seconds);
  return static_cast<StampNs>(whole) * 1000000000 + std::llround((seconds - whole) * 1e9);
}

// Fields of the servo's state JSON, with the type checked (a malformed state reads as absent).
std::string text(const nlohmann::json& j, const char* key) {
  const auto it = j.find(key);
  return it != j.end() && it->is_string() ? it->get<std::string>() : std::string();
}
long number(const nlohmann::json& j, const char* key, long fallback) {
  const auto it = j.find(key);
  return it != j.end() && it->is_number_integer() ? it->get<long>() : fallback;
}
bool flag(const nlohmann::json& j, const char* key) {
  const auto it = j.find(key);
  return it != j.end() && it->is_boolean() && it->get<bool>();
}

CameraIntrinsics scaled(CameraIntrinsics k, double s) {
  k.fx *= s, k.fy *= s, k.cx *= s, k.cy *= s;
  k.width = static_cast<int>(std::lround(k.width * s));
  k.height = static_cast<int>(std::lround(k.height * s));
  return k;
}

}  // namespace

void SimCameraTransport::log(LogLevel level, const std::string& text) {
  const char* prefix = level == LogLevel::Error ? "error: " : level == LogLevel::Warn ? "warning: " : "";
  std::fprintf(stderr, "%s%s\n", prefix, text.c_str());
}

SimCamera::SimCamera(const ParamLookup& p, SimCameraTransport& transport) : transport_(transport) {
  SimSettings settings = settingsFromParams(p);
  settings["method"] = "oracle";  // this node renders and judges; the method runs in the servo node
  sim_ = simRunConfigFrom(settings);
  // The camera clock delays each twist by the method's cost inside the simulator; here the servo node's real
  // compute and transport are the delay (free mode), or the lock-step waits for each answer.
  if (sim_.trial.clock.mode == SimClock::Mode::Camera)
    throw Error("~clock camera is artvs sim's; the simulated camera node takes fixed, wall or fps:F (or ~mode free)");
  const std::string mode = param(p, "mode", "lockstep");
  if (mode != "lockstep" && mode != "free") throw Error("~mode must be lockstep or free");
  c_.lockstep = mode == "lockstep";
  c_.rate = param(p, "rate", c_.rate);
  c_.scale = param(p, "scale", c_.scale);
  c_.depth_mm = param(p, "depth_encoding", "32FC1") == "16UC1";
  c_.instant_alignment = param(p, "instant_alignment", c_.instant_alignment);
  c_.judge = param(p, "judge", c_.judge);
  c_.max_frames = param(p, "max_frames", c_.max_frames);
  c_.command_timeout = param(p, "command_timeout", c_.command_timeout);
  c_.resend_after = param(p, "resend_after", c_.resend_after);
  c_.start_timeout = param(p, "start_timeout", c_.start_timeout);
  c_.result_path = param(p, "result", "");
  c_.frame_id = param(p, "frame_id", c_.frame_id);
  c_.world_frame = param(p, "world_frame", c_.world_frame);
  if (!(c_.rate > 0) || !(c_.scale > 0) || c_.scale > 4) throw Error("~rate must be > 0, ~scale in (0, 4]");
  if (!(c_.resend_after > 0) || !(c_.start_timeout >= 0)) throw Error("~resend_after must be > 0, ~start_timeout >= 0");
  trials_ = std::make_unique<SimTrials>(sim_, scaled(simulationCamera(), c_.scale));
  index_ = sim_.indices.empty() ? 0 : sim_.indices.front();
  setup_ = trials_->setup(index_);
  wMc_ = setup_.initial_wMc;
  if (const auto offset = numbers(p, "offset_from_desired")) {  // a start near the goal (grasp tests, demos)
    if (offset->size() != 3) throw Error("~offset_from_desired must be [dx, dy, dz] in metres");
    wMc_ = trials_->desiredPose() * Eigen::Translation3d((*offset)[0], (*offset)[1], (*offset)[2]);
  }
  if (const auto pose = numbers(p, "pose")) {
    const std::vector<double>& x = *pose;
    if (x.size() != 7) throw Error("~pose must be [x, y, z, qx, qy, qz, qw] (world from optical frame)");
    const Eigen::Quaterniond q(x[6], x[3], x[4], x[5]);
    if (std::abs(q.norm() - 1) > 1e-3) throw Error("~pose quaternion is not unit");
    wMc_ = Eigen::Translation3d(x[0], x[1], x[2]) * q.normalized();
  }
  initial_ = wMc_;
  et0_ = translationErrorCm(wMc_, trials_->desiredPose());
  er0_ = rotationErrorDeg(wMc_, trials_->desiredPose());
  desired_ = imageMessage(trials_->desired().image, Header{transport_.now(), c_.frame_id});
  transport_.publishDesired(desired_);
}

int SimCamera::run() {
  wall_start_ = wallSeconds();
  waitForServo();
  const std::string end = c_.lockstep ? runLockstep() : runFree();
  return finish(end);
}

void SimCamera::onTwist(const TwistMessage& twist) {
  // Free-running: the previous command ran until this one arrived, not the new one since the last frame (that would
  // hide the servo's latency from the loop).
  if (!c_.lockstep) advanceFree(wallSeconds());
  last_twist_ = twist;
  last_twist_wall_ = wallSeconds();
  have_twist_ = true;
}

void SimCamera::onRoll(double roll_rad) {
  if (!std::isfinite(roll_rad)) return;
  pending_roll_ = roll_rad;
}

void SimCamera::onState(const std::string& state_json) {
  try {
    nlohmann::json j = nlohmann::json::parse(state_json);
    if (flag(j, "has_desired")) servo_ready_ = true;
    // Lock-step judges each frame by its own state; free-running only the latest (nothing to keep).
    if (const long stamp = number(j, "stamp_ns", -1); c_.lockstep && stamp >= 0) states_[stamp] = j;
    latest_state_ = j;
  } catch (const std::exception&) {
    transport_.log(LogLevel::Warn, "unreadable servo state");
  }
}

void SimCamera::onGripper() {
  gripper_closed_ = true;
  depth_at_close_ = centreDepth();
}

void SimCamera::waitForServo() {
  // The servo node must hold the desired image before the first frame, or a recorded run would not replay.
  // A latched (transient-local) sample can still be lost when it is published while the servo's subscription is
  // being connected (seen once in CI with ROS 1: the servo node never got it), so it is sent again every
  // resend_after seconds until the servo node says it holds one. Before the first frame that only replaces the
  // desired view by the same image.
  const auto ready = [&] { return servo_ready_ && transport_.servoSubscribed(); };
  bool is_ready = false;
  for (double waited = 0; !is_ready && waited < c_.start_timeout; waited += c_.resend_after) {
    is_ready = transport_.spinFor(std::min(c_.resend_after, c_.start_timeout - waited), ready);
    if (!is_ready && !servo_ready_) transport_.publishDesired(desired_);
  }
  if (!is_ready) {
    char line[96];
    std::snprintf(line, sizeof line, "no servo node ready after %.0f s; publishing anyway", c_.start_timeout);
    transport_.log(LogLevel::Warn, line);
  }
}

double SimCamera::centreDepth() const {
  if (last_frame_.depth.empty()) return NAN;
  return last_frame_.depth.at<float>(last_frame_.depth.rows / 2, last_frame_.depth.cols / 2);
}

void SimCamera::publishFrame(StampNs stamp) {
  setup_.renderer->render(wMc_, last_frame_);
  const Header h{stamp, c_.frame_id};
  cv::Mat depth = last_frame_.depth;
  if (c_.depth_mm) {
    cv::Mat mm;
    cv::Mat finite = depth.clone();
    cv::patchNaNs(finite, 0);
    finite.convertTo(mm, CV_16U, 1000.0);
    depth = mm;
  }
  const CameraIntrinsics& k = trials_->camera();
  CameraInfoMessage info;
  info.header = h;
  info.width = static_cast<uint32_t>(k.width);
  info.height = static_cast<uint32_t>(k.height);
  const double K[9] = {k.fx, 0, k.cx, 0, k.fy, k.cy, 0, 0, 1};
  std::copy(K, K + 9, info.k);
  transport_.publishFrame(imageMessage(last_frame_.image, h), imageMessage(depth, h), info, wMc_, c_.world_frame);
  ++frames_;
}

void SimCamera::applyRoll() {
  if (!pending_roll_) return;
  if (c_.instant_alignment) wMc_ = rollAboutOpticalAxis(wMc_, *pending_roll_);
  // The angle a the servo node chose (it rolls by -a), to a micro-degree: the roll went through a float message.
  rotation_deg_ = std::fmod(std::round((-*pending_roll_ * 180 / M_PI + 360) * 1e6) / 1e6, 360.0);
  pending_roll_.reset();
}

// Ground-truth judging after a servo state (trial.cpp's rules): the end reason, or "" to go on.
std::string SimCamera::judge(const nlohmann::json& state) {
  const TrialConfig& t = sim_.trial;
  const double et = translationErrorCm(wMc_, trials_->desiredPose());
  const double er = rotationErrorDeg(wMc_, trials_->desiredPose());
  iterations_ = static_cast<int>(number(state, "iteration", iterations_));
  const std::string s = text(state, "state");
  if (!c_.judge) return frames_ >= c_.max_frames ? "max_frames" : "";
  if (s == "grasping" || s == "done") {
    // The servo converged and the grasp moves the camera on purpose: the trial is judged where servoing ended.
    if (!servo_end_) servo_end_ = ServoEnd{et, er, text(state, "stop_reason")};
    if (s == "done") {
      grasp_done_ = true;
      return servo_end_->reason;
    }
    return frames_ >= c_.max_frames ? "max_frames" : "";
  }
  if (et > t.divergence_factor * et0_) return "diverged";
  pose_settled_ = (et < 0.1 && er < 0.1 && s == "servoing") ? pose_settled_ + 1 : 0;
  if (iterations_ >= t.early_stop_after && pose_settled_ >= t.pose_settled_iterations) return "converged_pose";
  if (s == "converged" || s == "stopped" || s == "done") {
    const std::string reason = text(state, "stop_reason");
    return reason.empty() ? s : reason;
  }
  if (frames_ >= c_.max_frames) return "max_frames";
  return "";
}

std::string SimCamera::runLockstep() {
  const StampNs t0 = transport_.now();
  double sim_time = 0;
  for (;;) {
    if (!transport_.ok()) return "interrupted";
    const StampNs key = t0 + durationNs(sim_time);
    have_twist_ = false;
    const double sent = wallSeconds();
    double answered = 0;
    publishFrame(key);
    const double give_up = sent + c_.start_timeout;
    bool twist = false;
    while (true) {
      const bool got = transport_.spinFor(c_.resend_after, [&] {
        return pending_roll_.has_value() || (have_twist_ && last_twist_.header.stamp_ns == key);
      });
      if (got) {
        twist = !pending_roll_.has_value();
        answered = wallSeconds();
        break;
      }
      if (wallSeconds() > give_up || !transport_.ok()) return "servo_timeout";
      --frames_;
      publishFrame(key);  // lost or not yet served: the same frame again (the servo drops true duplicates)
    }
    if (!twist) {  // the alignment answer: roll (instantly here), then the next frame
      applyRoll();
      sim_time += 1.0 / 15;
      continue;
    }
    const double dt = sim_.trial.clock.step(answered - sent);
    sim_time += dt;
    wMc_ = integrateBodyTwist(wMc_, last_twist_.twist, dt);
    transport_.spinFor(1.0, [&] { return states_.count(key) > 0; });
    if (!states_.count(key)) continue;  // a zero twist without state (none expected): keep going
    const std::string end = judge(states_[key]);
    states_.erase(key);
    if (!end.empty()) return end;
  }
}

void SimCamera::advanceFree(double now) {
  // The robot executes the latest command from its arrival until the next one, and no longer than the timeout.
  if (have_twist_) {
    const double from = std::max(moved_until_, last_twist_wall_);
    const double to = std::min(now, last_twist_wall_ + c_.command_timeout);
    if (to > from) wMc_ = integrateBodyTwist(wMc_, last_twist_.twist, to - from);
  }
  moved_until_ = std::max(moved_until_, now);
}

std::string SimCamera::runFree() {
  const double period = 1.0 / c_.rate;
  double next = wallSeconds();
  moved_until_ = next;
  const double give_up = next + 3600;
  for (;;) {
    if (!transport_.ok()) return "interrupted";
    // At least one pass over the callbacks per frame: a camera behind its schedule (rendering slower than ~rate on a
    // loaded machine) spun for 0 s, i.e. never read a twist or a state again and stood still for good.
    transport_.spinFor(std::max(kMinSpin, next - wallSeconds()), [] { return false; });
    const double now = wallSeconds();
    next = std::max(next + period, now);  // late frames are dropped, not sent in a burst to catch up
    advanceFree(now);
    applyRoll();
    publishFrame(transport_.now());
    if (!latest_state_.is_null()) {
      const std::string end = judge(latest_state_);
      latest_state_ = nullptr;
      if (!end.empty()) return end;
    }
    if (now > give_up) return "max_time";
  }
}

int SimCamera::finish(const std::string& end) {
  const double et = servo_end_ ? servo_end_->et : translationErrorCm(wMc_, trials_->desiredPose());
  const double er = servo_end_ ? servo_end_->er : rotationErrorDeg(wMc_, trials_->desiredPose());
  const bool converged = end != "diverged" && end != "no_matches" && end != "servo_timeout" && end != "interrupted" &&
                         judgeConverged(et, er, et0_, er0_);
  nlohmann::json r = {{"index", index_},
                      {"mode", c_.lockstep ? "lockstep" : "free"},
                      {"clock", sim_.trial.clock.toString()},
                      {"perturbed", sim_.perturb},
                      {"converged", converged},
                      {"stop_reason", end},
                      {"iterations", iterations_},
                      {"frames", frames_},
                      {"et0_cm", et0_},
                      {"er0_deg", er0_},
                      {"et_cm", et},
                      {"er_deg", er},
                      {"rotation_deg", rotation_deg_},
                      {"ideal_rotation_deg", idealRotationDeg(initial_, trials_->desiredPose())},
                      {"gripper_closed", gripper_closed_},
                      {"grasp_done", grasp_done_},
                      {"depth_at_close_m", std::isfinite(depth_at_close_) ? depth_at_close_ : -1.0},
                      {"final_depth_m", centreDepth()},
                      {"wall_s", wallSeconds() - wall_start_}};
  const std::string record = r.dump();
  if (!c_.result_path.empty()) {
    std::ofstream f(c_.result_path);
    f << record << '\n';
    if (!f) transport_.log(LogLevel::Error, "cannot write " + c_.result_path);
  }
  transport_.publishResult(record);
  transport_.log(LogLevel::Info, "trial " + std::to_string(index_) + " ended (" + end + "): " + record);
  return 0;
}

}  // namespace artvs::node
