#pragma once
// How simulated time advances per servo iteration (SIMULATION.md "Time"): a fixed step (default 1/15 s), the
// measured compute time of the iteration (the wall-clock behaviour of the Gazebo reference), 1/F for a given F, or
// the camera clock: frames at F Hz, each result acting only once its cost has elapsed (CameraTimeline).
#include <string>
#include <vector>

#include "artvs/core/types.h"

namespace artvs {

struct SimClock {
  enum class Mode { Fixed, Wall, Fps, Camera };
  Mode mode = Mode::Fixed;
  double fps = 15.0;  // Fixed uses 15, Fps the given rate, Camera the camera's frame rate
  // Camera: seconds from the start of a computation to its result (a given method cost, e.g. the DINOv3-S tiled
  // iteration measured by bench_servo_cost); negative: the iteration's measured compute time.
  double cost_s = -1;

  // Parses "fixed", "wall", "fps:F" or "camera[:F]" (F > 0, camera default 15); Error otherwise.
  static SimClock parse(const std::string& text);
  std::string toString() const;
  // "measured" or a number of seconds >= 0 (the settings key method_cost); Error otherwise.
  static double parseCost(const std::string& text);
  // Seconds of simulated motion for an iteration that took compute_s to compute (not the camera clock).
  double step(double compute_s) const { return mode == Mode::Wall ? compute_s : 1.0 / fps; }
  // Camera: the delay of a result that took compute_s to compute.
  double cost(double compute_s) const { return cost_s >= 0 ? cost_s : compute_s; }
};

// The camera clock's timeline (a synchronous loop, as a robot runs it): frame j is captured at j / F; a
// computation starts on the newest frame when the previous one has ended (waiting for the next frame when that one
// was used already), its result arrives `cost` seconds after the start, and the robot executes each command from
// its arrival until the next one arrives (zero before the first). With cost 0 this is the fixed clock at 1/F.
class CameraTimeline {
 public:
  CameraTimeline(double fps, const Pose& start);

  struct Slot {
    int frame = 0;          // index j of the frame the computation runs on
    double frame_time = 0;  // its capture time j / F
    double start = 0;       // when the computation starts (>= frame_time: the frame is this old then)
    Pose wMc;               // the camera at capture time
  };
  // The next computation's frame; moves the robot to its capture time.
  Slot nextSlot();
  // The result of the computation started by the last nextSlot(): `command` acts from start + cost on.
  void deliver(const Twist& command, double cost);
  // When the next computation starts: the end of the current cycle, where a trial judges its pose.
  double cycleEnd() const;
  // The camera at time t >= the last capture time, under the commands delivered so far.
  Pose poseAt(double t) const;

 private:
  struct Arrival {
    double time;
    Twist command;
  };
  int nextFrame() const;
  static void advance(double& now, Pose& pose, Twist& active, std::vector<Arrival>& pending, double t);

  double fps_;
  double now_ = 0;  // the time of pose_
  Pose pose_;
  Twist active_ = Twist::Zero();
  std::vector<Arrival> pending_;  // delivered, not yet arrived at now_, in time order
  int last_frame_ = -1;
  double start_ = 0;    // of the current computation
  double free_at_ = 0;  // when the last computation ended
};

}  // namespace artvs
