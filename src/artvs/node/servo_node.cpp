#include "artvs/node/servo_node.h"

#include <chrono>

#include <spdlog/spdlog.h>

#include "artvs/core/error.h"
#include "artvs/live/match_overlay.h"

namespace artvs::node {

ServoNode::ServoNode(const ParamLookup& params, ServoNodeOutputs& outputs, Clock now)
    : params_(params), out_(outputs), core_(params, std::move(now)) {
  timeout_s_ = param(params_, "timeout", timeout_s_);
  if (!(timeout_s_ > 0)) throw Error("~timeout must be > 0");
  gripper_close_value_ = param(params_, "gripper/close_value", gripper_close_value_);
  const double slop = param(params_, "sync_slop", 0.0);
  if (!(slop >= 0)) throw Error("~sync_slop must be >= 0 (seconds)");
  sync_ = FrameSync(static_cast<StampNs>(slop * 1e9));
  worker_ = std::thread([this] { methodLoop(); });
  watchdog_ = std::thread([this] { watchdogLoop(); });
}

ServoNode::~ServoNode() {
  quit_ = true;
  frame_ready_.notify_all();
  quit_cv_.notify_all();
  if (worker_.joinable()) worker_.join();
  if (watchdog_.joinable()) watchdog_.join();
}

const std::vector<std::string>& ServoNode::serviceNames() {
  static const std::vector<std::string> names = {"start", "stop", "reset", "capture_desired", "load_desired"};
  return names;
}

double ServoNode::wallNow() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

void ServoNode::offer(std::optional<SyncedFrame> f) {
  if (!f) return;
  {
    std::lock_guard<std::mutex> lock(sync_mutex_);
    pending_ = std::move(f);  // an older frame not yet taken is dropped: the newest frame only
  }
  frame_ready_.notify_one();
}

template <typename Message, typename Add>
void ServoNode::receive(Message m, std::atomic<double>& seen, Add add) {
  seen = wallNow();  // for the watchdog's diagnosis: which stream stopped
  std::optional<SyncedFrame> f;
  {
    std::lock_guard<std::mutex> lock(sync_mutex_);
    f = (sync_.*add)(std::move(m));
  }
  offer(std::move(f));
}

void ServoNode::onColour(ImageMessage m) { receive(std::move(m), colour_wall_, &FrameSync::addColour); }
void ServoNode::onDepth(ImageMessage m) { receive(std::move(m), depth_wall_, &FrameSync::addDepth); }
void ServoNode::onInfo(CameraInfoMessage m) { receive(std::move(m), info_wall_, &FrameSync::addInfo); }

void ServoNode::onDesired(const ImageMessage& m) {
  std::lock_guard<std::mutex> core(core_mutex_);
  FrameResult r;
  try {
    core_.setDesired(m);
    spdlog::info("artvs servo node: desired image {}x{} received", m.width, m.height);
    r.state = core_.stateJson(core_.now());
  } catch (const Error& e) {
    spdlog::error("artvs servo node: desired image refused: {}", e.what());
    r = core_.fault(e.what(), core_.now(), frame_id_);
  }
  running_ = core_.running();
  std::lock_guard<std::mutex> lock(publish_mutex_);
  publish(r);
}

TriggerResult ServoNode::call(const std::string& service) {
  if (service == "start") return trigger([this] { core_.start(); }, service);
  if (service == "reset") return trigger([this] { core_.reset(); }, service);
  if (service == "capture_desired") return trigger([this] { core_.captureDesired(); }, service);
  if (service == "load_desired")  // read now: set the parameter, then call
    return trigger([this] { core_.setDesiredFromFile(param(params_, "desired_image", "")); }, service);
  if (service == "stop") {
    // The zero twist leaves now, before the method has returned; the run is stopped when it has.
    {
      std::lock_guard<std::mutex> lock(publish_mutex_);
      stopping_ = true;
    }
    raise("stopped_by_user");
    return trigger(
        [this] {
          core_.stop("stopped_by_user");
          std::lock_guard<std::mutex> lock(publish_mutex_);
          pending_fault_.clear();
          stopping_ = false;
        },
        service);
  }
  return {false, "unknown service '" + service + "'"};
}

TriggerResult ServoNode::trigger(const std::function<void()>& action, const std::string& what) {
  std::lock_guard<std::mutex> core(core_mutex_);
  TriggerResult res;
  try {
    action();
    res = {true, what + ": ok"};
  } catch (const std::exception& e) {
    res = {false, what + ": " + e.what()};
  }
  running_ = core_.running();
  FrameResult r;
  r.state = core_.stateJson(core_.now());
  std::lock_guard<std::mutex> lock(publish_mutex_);
  publish(r);
  return res;
}

void ServoNode::methodLoop() {
  for (;;) {
    std::optional<SyncedFrame> f;
    {
      std::unique_lock<std::mutex> lock(sync_mutex_);
      frame_ready_.wait(lock, [this] { return quit_ || pending_.has_value(); });
      if (quit_) return;
      f = std::move(pending_);
      pending_.reset();
    }
    onFrame(*f);
  }
}

void ServoNode::onFrame(const SyncedFrame& f) {
  const double entry = wallNow();
  frame_wall_ = entry;
  std::lock_guard<std::mutex> core(core_mutex_);
  FrameResult r = core_.process(f.colour, f.depth, f.info);
  const double node_s = wallNow() - entry;
  const StampNs stamp = f.colour.header.stamp_ns;
  std::lock_guard<std::mutex> lock(publish_mutex_);
  if (!f.colour.header.frame_id.empty()) frame_id_ = f.colour.header.frame_id;
  if (!pending_fault_.empty() || stopping_) {
    // A stop or the watchdog spoke while the method computed (or a stop is on its way to the run): its zero is
    // out; this command must not follow it.
    r = core_.fault(stopping_ ? "stopped_by_user" : pending_fault_, stamp, frame_id_);
    pending_fault_.clear();
  } else if (r.twist && node_s > timeout_s_) {
    // A command computed for longer than the watchdog timeout acts on a stale view of the scene: not sent.
    r = core_.fault("stale_command", stamp, frame_id_);
  }
  running_ = core_.running();
  if (!r.state.is_null()) {
    r.state["node_ms"] = node_s * 1e3;  // from the synchronised frame to its command, the method included
    r.state["publish_ms_prev"] = last_publish_ms_;
  }
  const double before_publish = wallNow();
  publish(r);
  last_publish_ms_ = (wallNow() - before_publish) * 1e3;
}

void ServoNode::raise(const std::string& reason) {
  std::unique_lock<std::mutex> core(core_mutex_, std::try_to_lock);
  if (core.owns_lock()) {  // the method is not computing: the run takes the fault at once
    const FrameResult r = core_.fault(reason, core_.now(), frame_id_);
    std::lock_guard<std::mutex> lock(publish_mutex_);
    publish(r);
    return;
  }
  std::lock_guard<std::mutex> lock(publish_mutex_);
  publishZeroNow(reason);
  pending_fault_ = reason;
}

void ServoNode::watchdogLoop() {
  const auto period = std::chrono::duration<double>(timeout_s_ / 5);
  std::unique_lock<std::mutex> wait_lock(quit_mutex_);
  while (!quit_) {
    quit_cv_.wait_for(wait_lock, period, [this] { return quit_.load(); });
    if (quit_) return;
    const double now = wallNow();
    {
      std::lock_guard<std::mutex> lock(publish_mutex_);
      if (!running_ || now - frame_wall_ <= timeout_s_) {
        faulted_ = false;
        continue;
      }
      if (faulted_) continue;  // one zero twist per fault
      faulted_ = true;
    }
    std::string reason = "no_fresh_frame";
    if (now - info_wall_ > timeout_s_) reason = "no_camera_info";
    if (now - colour_wall_ > timeout_s_ || now - depth_wall_ > timeout_s_) reason = "no_fresh_frame";
    raise(reason);
  }
}

void ServoNode::shutdown() {
  if (shut_down_) return;
  shut_down_ = true;
  quit_ = true;
  frame_ready_.notify_all();
  quit_cv_.notify_all();
  if (worker_.joinable()) worker_.join();
  if (watchdog_.joinable()) watchdog_.join();
  // The last word to the robot is a zero twist.
  std::lock_guard<std::mutex> core(core_mutex_);
  const FrameResult r = core_.fault("node_shutdown", core_.now(), frame_id_);
  std::lock_guard<std::mutex> lock(publish_mutex_);
  publish(r);
}

void ServoNode::publishZeroNow(const std::string& reason) {
  const StampNs now = core_.now();  // the clock only: no core_ state
  FrameResult r;
  r.twist = TwistMessage{Header{now, frame_id_}, Twist::Zero()};
  r.state = last_state_.is_null() ? nlohmann::json::object() : last_state_;
  r.state["fault"] = reason;
  r.state["stamp"] = static_cast<double>(now) * 1e-9;
  r.state["stamp_ns"] = now;
  publish(r);
}

void ServoNode::publish(const FrameResult& r) {
  if (r.alignment_roll_rad) out_.publishRoll(*r.alignment_roll_rad);
  if (!r.state.is_null()) {
    out_.publishState(r.state.dump());
    last_state_ = r.state;
  }
  if (r.twist) out_.publishTwist(*r.twist);
  if (r.close_gripper) out_.publishGripper(gripper_close_value_);
  // Only a method frame has matches, and its caller holds core_mutex_: reading the desired image is safe.
  if (!r.matches.empty() && !core_.desiredImage().empty() && out_.wantsDebugImage()) {
    const StampNs stamp = r.twist ? r.twist->header.stamp_ns : core_.now();
    out_.publishDebugImage(
        imageMessage(drawMatchOverlay(core_.desiredImage(), r.image, r.matches), Header{stamp, frame_id_}));
  }
}

}  // namespace artvs::node
