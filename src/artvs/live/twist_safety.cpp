#include "artvs/live/twist_safety.h"

#include <algorithm>
#include <cmath>

#include "artvs/core/error.h"

namespace artvs {

Twist saturateTwist(const Twist& v, double max_linear, double max_angular) {
  double scale = 1.0;
  for (int i = 0; i < 6; ++i) {
    const double limit = i < 3 ? max_linear : max_angular;
    if (std::abs(v[i]) > limit) scale = std::min(scale, limit / std::abs(v[i]));
  }
  return v * scale;
}

CommandFilter::CommandFilter(const TwistLimits& limits) : limits_(limits) {
  const auto positive = [](double x) { return std::isfinite(x) && x > 0; };
  if (!positive(limits.max_linear) || !positive(limits.max_angular))
    throw Error("twist limits must be positive and finite (max_linear, max_angular)");
  if (!std::isfinite(limits.ramp_in_s) || limits.ramp_in_s < 0) throw Error("ramp_in_s must be >= 0");
}

Twist CommandFilter::apply(const Twist& raw, double t, std::string* reason) const {
  if (!raw.allFinite()) {
    if (reason) *reason = "non_finite_command";
    return Twist::Zero();
  }
  double ramp = 1.0;
  if (limits_.ramp_in_s > 0) ramp = std::clamp((t - ramp_start_) / limits_.ramp_in_s, 0.0, 1.0);
  return saturateTwist(raw * ramp, limits_.max_linear, limits_.max_angular);
}

}  // namespace artvs
