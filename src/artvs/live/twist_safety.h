#pragma once
// The last stage before a velocity reaches a robot: never NaN or infinite, never above the limits, no jump when
// servoing begins (LIVE.md "Saturation"). Everything here is pure arithmetic, so a ROS node and a test share it.
#include <string>

#include "artvs/core/types.h"

namespace artvs {

struct TwistLimits {
  double max_linear = 0.1;   // m/s, each of vx, vy, vz
  double max_angular = 0.5;  // rad/s, each of wx, wy, wz
  double ramp_in_s = 1.0;    // linear ramp of the command from 0 to full over this time after (re)start; 0: off
};

// Scales all six components by one factor so that each is within its limit (vpRobot::saturateVelocities): the
// direction of motion is kept. Limits must be positive.
Twist saturateTwist(const Twist& v, double max_linear, double max_angular);

// Ramp-in, non-finite guard and saturation of a stream of commands, in that order.
class CommandFilter {
 public:
  explicit CommandFilter(const TwistLimits& limits);  // Error on a non-positive or non-finite limit
  // Restarts the ramp at time t (seconds, any monotonic clock): the next commands start from zero again.
  void restartRamp(double t) { ramp_start_ = t; }
  // The command to publish at time t for the law's command `raw`. A non-finite component gives zero, and
  // `reason` (when given) says "non_finite_command"; otherwise reason is left untouched.
  Twist apply(const Twist& raw, double t, std::string* reason = nullptr) const;
  const TwistLimits& limits() const { return limits_; }

 private:
  TwistLimits limits_;
  double ramp_start_ = 0;
};

}  // namespace artvs
