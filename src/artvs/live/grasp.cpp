#include "artvs/live/grasp.h"

#include <algorithm>
#include <cmath>

#include "artvs/core/error.h"

namespace artvs {

GraspSequence::GraspSequence(const GraspConfig& config, double median_depth_m) : config_(config) {
  if (!std::isfinite(median_depth_m) || median_depth_m <= 0) throw Error("grasp: no valid target depth");
  if (!(config.speed > 0) || !(config.lift >= 0) || !(config.nominal_period > 0) || !(config.close_wait_s >= 0))
    throw Error("grasp: speed and nominal_period must be > 0, lift and close_wait_s >= 0");
  descent_ = std::max(0.0, median_depth_m - config.offset);
  if (descent_ > config.max_descent)
    throw Error("grasp: descent of " + std::to_string(descent_) + " m exceeds max_descent");
}

void GraspSequence::halt(double t) {
  if (started_ && std::isfinite(t) && t > last_t_) {
    travelled_ += std::abs(last_vz_) * (t - last_t_);
    last_t_ = t;
  }
  last_vz_ = 0;
}

GraspSequence::Step GraspSequence::step(double t) {
  if (started_) {
    last_dt_ = std::max(0.0, t - last_t_);
    travelled_ += std::abs(last_vz_) * last_dt_;
  }
  started_ = true;
  last_t_ = t;
  const double period = last_dt_ > 0 ? last_dt_ : config_.nominal_period;
  Step out;
  // The speed that ends a stage of length `goal` exactly at a frame boundary.
  const auto speedFor = [&](double goal) { return std::min(config_.speed, std::max(0.0, goal - travelled_) / period); };
  if (stage_ == Stage::Descend && travelled_ >= descent_ - 1e-9) {
    stage_ = Stage::Close;
    close_started_ = t;
    out.close_gripper = true;
  }
  if (stage_ == Stage::Close && t - close_started_ >= config_.close_wait_s) {
    stage_ = Stage::Lift;
    travelled_ = 0;
  }
  if (stage_ == Stage::Lift && travelled_ >= config_.lift - 1e-9) stage_ = Stage::Done;
  switch (stage_) {
    case Stage::Descend:
      out.command[2] = speedFor(descent_);  // +z: towards the target
      out.stage = "descend";
      break;
    case Stage::Close: out.stage = "close"; break;
    case Stage::Lift:
      out.command[2] = -speedFor(config_.lift);
      out.stage = "lift";
      break;
    case Stage::Done:
      out.stage = "done";
      out.done = true;
      break;
  }
  last_vz_ = out.command[2];
  return out;
}

}  // namespace artvs
