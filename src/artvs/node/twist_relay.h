#pragma once
// The servo node's camera-frame twist as a robot's velocity interface wants it, with a robot's timing: MoveIt Servo
// reads TwistStamped in the tool frame (`tool0`) and halts when commands stop arriving, so the relay re-sends the
// latest valid command at a fixed rate with fresh stamps, and sends one zero at once on every fault (a zero or
// non-finite input, a missing transform, an input older than the timeout, a stop or shutdown). Middleware-free:
// the ROS 2 program (ros2/) feeds it commands and static transforms and calls tick() at the rate.
#include <functional>
#include <map>
#include <optional>
#include <string>

#include "artvs/node/node_messages.h"
#include "artvs/node/servo_core.h"

namespace artvs::node {

// Static transforms as /tf_static gives them (parent -> child, x_parent = T x_child), chained through parents.
class StaticTransforms {
 public:
  void set(const std::string& parent, const std::string& child, const Pose& parent_from_child);
  // The pose of `frame` in `target` (x_target = T x_frame), or nullopt when the chain does not join them.
  std::optional<Pose> lookup(const std::string& target, const std::string& frame) const;

 private:
  std::map<std::string, std::pair<std::string, Pose>> parent_of_;  // child -> (parent, parent_from_child)
};

struct TwistRelayConfig {
  std::string tool_frame = "tool0";
  std::optional<Pose> tool_from_camera;         // given: used for every command; otherwise from the static transforms
  double rate_hz = 100;                         // re-send rate while a command is valid
  double timeout_s = 0.5;                       // an input older than this (wall time) is not re-sent: one zero instead
  double max_linear = 0.25, max_angular = 1.0;  // saturation in the tool frame (the servo node's limits come first)
};

class TwistRelay {
 public:
  using Publish = std::function<void(const TwistMessage& tool_twist, const std::string& why)>;
  // now: the stamps' clock; wall: seconds on a monotonic clock, for the timeout. Error on a bad config.
  TwistRelay(const TwistRelayConfig& config, Publish publish, Clock now, std::function<double()> wall);
  // One command of the servo node (camera optical frame, its frame_id naming the camera frame): sent at once.
  void onCommand(const TwistMessage& camera_twist);
  StaticTransforms& transforms() { return transforms_; }
  // At rate_hz: the latest command again with a fresh stamp while valid; one zero when it has just gone stale.
  void tick();
  void stop(const std::string& why);  // a zero now, nothing re-sent until the next command
  bool active() const { return active_; }
  const std::string& lastReason() const { return last_reason_; }

 private:
  void send(const Twist& v, const std::string& why);
  TwistRelayConfig config_;
  Publish publish_;
  Clock now_;
  std::function<double()> wall_;
  StaticTransforms transforms_;
  Twist latest_ = Twist::Zero();
  double received_wall_ = 0;
  bool active_ = false;  // a non-zero command is being re-sent
  std::string last_reason_;
};

}  // namespace artvs::node
