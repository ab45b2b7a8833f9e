#pragma once
// How simulated time advances per servo iteration (SIMULATION.md "Time"): a fixed step (default 1/15 s), the
// measured compute time of the iteration (the wall-clock behaviour of the Gazebo reference), 1/F for a given F, or
// the camera clock: frames at F Hz, each result acting only once its cost has elapsed (CameraTimeline).
#include <optional>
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
  // Camera: the cost of a computation in ART-VS's coarse phase, when given (>= 0). A coarse iteration is one
  // forward pass at native resolution against the tiled pass's 36 (DINOv3-S bf16: 25 ms against 720 ms,
  // bench_servo_cost), so charging it the tiled cost would make the coarse phase 29 times slower than it is.
  double coarse_cost_s = -1;

  // Parses "fixed", "wall", "fps:F" or "camera[:F]" (F > 0, camera default 15); Error otherwise.
  static SimClock parse(const std::string& text);
  std::string toString() const;
  // "measured" or a number of seconds >= 0 (the settings key method_cost); Error otherwise.
  static double parseCost(const std::string& text);
  // Seconds of simulated motion for an iteration that took compute_s to compute (not the camera clock).
  double step(double compute_s) const { return mode == Mode::Wall ? compute_s : 1.0 / fps; }
  // Camera: the delay of a result that took compute_s to compute, in the coarse phase or not. A given tiled cost is
  // for the pass over every tile; a scheduled pass that encodes a share of them is charged that share of it (the
  // backbone is 98 % of a tiled DINOv3-S pass, 705.8 of 719.6 ms, and matching skips the tiles not encoded too).
  double cost(double compute_s, bool coarse, double tile_share = 1.0) const {
    if (coarse && coarse_cost_s >= 0) return coarse_cost_s;
    return cost_s >= 0 ? cost_s * (coarse ? 1.0 : tile_share) : compute_s;
  }
};

// The robot of the camera clock: it executes each command from the time it arrives until the next one arrives
// (zero before the first), so that a result acts on a camera that moved since the frame it was computed on.
class RobotMotion {
 public:
  explicit RobotMotion(const Pose& start) : pose_(start) {}
  // `command` acts from `time` on (times in arrival order, none before the robot's present).
  void command(double time, const Twist& command);
  // Moves the robot to time t >= its present (commands arrived by t executed) and returns its pose.
  const Pose& moveTo(double t);
  // The camera at time t >= the present under the commands given so far, the robot left where it is.
  Pose poseAt(double t) const;
  double now() const { return now_; }

 private:
  struct Arrival {
    double time;
    Twist command;
  };
  static void advance(double& now, Pose& pose, Twist& active, std::vector<Arrival>& pending, double t);

  double now_ = 0;  // the time of pose_
  Pose pose_;
  Twist active_ = Twist::Zero();
  std::vector<Arrival> pending_;  // given, not yet arrived at now_, in time order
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
  Pose poseAt(double t) const { return robot_.poseAt(t); }

 private:
  int nextFrame() const;

  double fps_;
  RobotMotion robot_;
  int last_frame_ = -1;
  double start_ = 0;    // of the current computation
  double free_at_ = 0;  // when the last computation ended
};

// The multi-rate loop's method schedule on the camera clock (docs/camera-rate.md): the law runs on every frame j
// (captured at j / F); the method computes back to back, each computation on the newest frame when it starts (the
// next frame when that one was computed on already), its result taken on the first frame captured at or after
// start + cost. With cost 0 every frame is computed on and taken at once: the zero-cost loop at F.
class RefreshSchedule {
 public:
  explicit RefreshSchedule(double fps) : fps_(fps) {}

  struct Computation {
    int frame = -1;      // the frame it runs on
    double start = 0;    // when it starts (>= the frame's capture time)
    double arrival = 0;  // start + cost
  };
  // At frame j (frames in order, from 0): the computation whose result is taken on frame j, if any.
  std::optional<Computation> resultAt(int j) const;
  // At frame j, after resultAt's result was taken: the computation that starts by frame j, if the method is free
  // (on frame j - 1 when it became free before frame j was captured and that frame is new to it). Its cost is
  // given next (setCost), once known: a measured cost is the computation's own time.
  std::optional<Computation> startAt(int j);
  void setCost(double cost);
  // Called once the result of resultAt(j) has been taken.
  void taken() { busy_.reset(); }
  bool busy() const { return busy_.has_value(); }

 private:
  double fps_;
  std::optional<Computation> busy_;
  double free_at_ = 0;
  int last_frame_ = -1;
};
}  // namespace artvs
