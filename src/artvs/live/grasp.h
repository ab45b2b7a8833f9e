#pragma once
// The grasp after convergence (LIVE.md "Grasp"): descend along the camera's optical axis by the target's median
// depth less an offset, close the gripper, lift. Open loop on the commanded velocity: progress is the commanded
// speed integrated over the time between frames, as the robot executes it.
#include <string>

#include "artvs/core/types.h"

namespace artvs {

struct GraspConfig {
  bool enabled = false;
  double offset = 0.05;              // m: stop this far before the target (the gripper's reach beyond the camera)
  double speed = 0.03;               // m/s, descent and lift
  double max_descent = 0.5;          // m: a longer descent (bad depth) is refused
  double close_wait_s = 1.0;         // s the gripper is given to close before the lift
  double lift = 0.10;                // m
  double nominal_period = 1.0 / 15;  // s between frames assumed before two frames have been seen
};

class GraspSequence {
 public:
  // Error when the median depth is not finite and positive, the descent exceeds max_descent or the speeds are bad.
  GraspSequence(const GraspConfig& config, double median_depth_m);
  struct Step {
    Twist command = Twist::Zero();  // camera frame
    bool close_gripper = false;     // true exactly once, when the descent is complete
    bool done = false;
    std::string stage;  // descend, close, lift, done
  };
  // The command until the next frame; t is the frame's time in seconds (any monotonic clock).
  Step step(double t);
  // A zero command was sent at time t (a fault): the last step's motion ran until t and stopped there.
  void halt(double t);
  double descent() const { return descent_; }

 private:
  enum class Stage { Descend, Close, Lift, Done };
  GraspConfig config_;
  double descent_ = 0;
  Stage stage_ = Stage::Descend;
  double last_t_ = 0, last_dt_ = 0, last_vz_ = 0;
  bool started_ = false;
  double travelled_ = 0;  // along the stage's direction, m
  double close_started_ = 0;
};

}  // namespace artvs
