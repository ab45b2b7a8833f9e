#include "artvs/node/twist_relay.h"

#include <cmath>

#include "artvs/core/error.h"
#include "artvs/live/twist_frame.h"
#include "artvs/live/twist_safety.h"

namespace artvs::node {

void StaticTransforms::set(const std::string& parent, const std::string& child, const Pose& parent_from_child) {
  parent_of_[child] = {parent, parent_from_child};
}

std::optional<Pose> StaticTransforms::lookup(const std::string& target, const std::string& frame) const {
  // Both frames up to their roots; they join at the first common ancestor (a tree: no cycles by construction,
  // but a bounded walk all the same, as the input comes from the network).
  const auto toRoot = [this](std::string f) {
    std::map<std::string, Pose> chain;  // ancestor -> ancestor_from_f
    Pose acc = Pose::Identity();
    chain[f] = acc;
    for (size_t i = 0; i < parent_of_.size(); ++i) {
      const auto it = parent_of_.find(f);
      if (it == parent_of_.end()) break;
      acc = it->second.second * acc;
      f = it->second.first;
      if (chain.count(f)) break;
      chain[f] = acc;
    }
    return chain;
  };
  const auto from_frame = toRoot(frame), from_target = toRoot(target);
  for (const auto& [ancestor, a_from_frame] : from_frame)
    if (const auto it = from_target.find(ancestor); it != from_target.end())
      return it->second.inverse() * a_from_frame;  // target_from_ancestor * ancestor_from_frame
  return std::nullopt;
}

TwistRelay::TwistRelay(const TwistRelayConfig& config, Publish publish, Clock now, std::function<double()> wall)
    : config_(config), publish_(std::move(publish)), now_(std::move(now)), wall_(std::move(wall)) {
  if (!(config_.rate_hz > 0) || !(config_.timeout_s > 0) || !(config_.max_linear > 0) || !(config_.max_angular > 0))
    throw Error("the twist relay's rate, timeout, max_linear and max_angular must be > 0");
  if (config_.tool_frame.empty()) throw Error("the twist relay needs a tool frame");
}

void TwistRelay::send(const Twist& v, const std::string& why) {
  last_reason_ = why;
  publish_(TwistMessage{Header{now_(), config_.tool_frame}, v}, why);
}

void TwistRelay::onCommand(const TwistMessage& c) {
  received_wall_ = wall_();
  std::string why;
  std::optional<Pose> tMc = config_.tool_from_camera;
  if (!tMc) tMc = transforms_.lookup(config_.tool_frame, c.header.frame_id);
  if (!c.twist.allFinite()) why = "non_finite_command";
  else if (!tMc) why = "no_transform: " + config_.tool_frame + " <- '" + c.header.frame_id + "'";
  else if (c.twist.isZero(0)) why = "zero_command";  // the servo node's fault or stop: zero, not re-sent
  if (!why.empty()) {
    active_ = false;
    latest_ = Twist::Zero();
    return send(latest_, why);
  }
  // The body's twist at tool0's origin, in tool0's axes (LIVE.md): what MoveIt Servo reads in frame tool0.
  latest_ = saturateTwist(twistInFrame(c.twist, *tMc), config_.max_linear, config_.max_angular);
  active_ = true;
  send(latest_, "command");
}

void TwistRelay::tick() {
  if (!active_) return;
  if (wall_() - received_wall_ > config_.timeout_s) {
    active_ = false;
    latest_ = Twist::Zero();
    return send(latest_, "stale_command");
  }
  send(latest_, "resend");
}

void TwistRelay::stop(const std::string& why) {
  active_ = false;
  latest_ = Twist::Zero();
  send(latest_, why);
}

}  // namespace artvs::node
