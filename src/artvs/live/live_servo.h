#pragma once
// A servo run on a live camera (LIVE.md): the method and the IBVS law of the simulator, plus what a robot needs
// around them: rotation alignment executed as a commanded roll, stop rules without ground truth, the safety filter
// on every command, faults that end in a zero twist with a reason, and the grasp after convergence. Middleware-free:
// the ROS node (ros/) feeds it frames and publishes what it returns; a ROS 2 node would do the same.
#include <cstdint>
#include <deque>
#include <future>
#include <memory>
#include <optional>
#include <string>
#include <utility>

#include "artvs/live/grasp.h"
#include "artvs/live/twist_safety.h"
#include "artvs/roi/roi_tracking.h"
#include "artvs/servoing/convergence.h"
#include "artvs/servoing/ibvs.h"
#include "artvs/servoing/match_tracking.h"
#include "artvs/servoing/servo_method.h"

namespace artvs {

// Synchronous: the method runs on each frame it is given and the command waits for it (a 0.7-1.3 s tiled iteration
// on a CPU: the loop runs at 1-2 Hz on frames one computation old). MultiRate (docs/camera-rate.md): the method runs
// on a worker thread, back to back on the newest frame; MatchTracker carries its matches to every frame and the law
// runs on every frame, as the simulator's multi-rate loop does.
enum class LiveLoop { Synchronous, MultiRate };

struct LiveServoConfig {
  IbvsParams ibvs;
  TwistLimits limits;
  StopRules stop;
  int max_iterations = 1500;
  bool rotation_alignment = true;  // when the method offers it
  // false: the roll is commanded here, about the optical axis, before servoing starts (a robot). true: the caller
  // executes it (LiveOutput::alignment_roll_rad) before the next frame, as the simulator's instant roll does.
  bool external_alignment = false;
  double roll_speed = 0.3;           // rad/s of the commanded alignment roll (the limits apply as well)
  double roll_tolerance_rad = 1e-3;  // the roll is done when this close
  double nominal_period = 1.0 / 15;  // s between frames assumed before two frames have been seen
  GraspConfig grasp;
  uint64_t seed = 0;  // the method's sampling generator, per run
  LiveLoop loop = LiveLoop::Synchronous;
  MatchTrackingParams tracking;  // MultiRate: the point carrier
  // MultiRate: a command from features older than this (seconds from the frame their refresh was computed on to
  // now) is refused ("stale_features"): carried points drift, and a stalled method must not steer on old ones.
  double max_feature_age_s = 5.0;
};

enum class LiveState { Idle, Aligning, Servoing, Converged, Grasping, Done, Stopped };
const char* liveStateName(LiveState state);  // "idle", "aligning", ...

// What the state topic says after each frame or fault.
struct LiveReport {
  LiveState state = LiveState::Idle;
  Phase phase = Phase::Coarse;
  int iteration = 0;  // servo iterations so far in this run (alignment and grasp frames excluded)
  int matches = 0;
  double mean_px = 0;
  bool converged = false;
  std::string stop_reason;   // why the run ended: converged_pixels, velocity_settled, max_iterations, no_matches, ...
  std::string fault;         // why the last command was zero although servoing ("" when it was not a fault)
  double rotation_deg = -1;  // the alignment angle a chosen (-1: not aligned yet / method does not align)
  // The depth-rectified alignment: the current view's tilt it undid (degrees); -1: the views were scored as they are
  // (the option is off, or a frame lacked depth, as a desired image without depth does).
  double align_tilt_deg = -1;
  double method_s = 0;  // the method's compute for this frame
  double grasp_descent_m = 0;
  std::string grasp_stage;
  // ROI mode: the last frame's box (none when lost) and where it came from (tracker, detector, cached, lost).
  std::optional<cv::Rect2d> roi;
  std::string roi_source;
  // The multi-rate loop: the age of the features behind this command (seconds since the frame their refresh was
  // computed on; -1: none or the synchronous loop), the refreshes taken so far in this run, and the frames since
  // the last one.
  bool multirate = false;
  double feature_age_s = -1;
  int refreshes = 0;
};

struct LiveOutput {
  Twist command = Twist::Zero();  // camera optical frame; finite and within the limits
  bool has_command = true;        // false: nothing to publish for this frame (external alignment handed over)
  std::optional<double> alignment_roll_rad;  // external alignment: the roll about the optical axis to execute now
  bool close_gripper = false;
  Correspondences matches;  // of this iteration, for an overlay
  LiveReport report;
};

class LiveServo {
 public:
  LiveServo(std::unique_ptr<ServoMethod> method, const LiveServoConfig& config);
  LiveServo(const LiveServo&) = delete;  // the multi-rate worker holds `this`
  LiveServo& operator=(const LiveServo&) = delete;

  // The goal view; Error when its image is empty. Replacing it during a run stops the run ("desired_replaced").
  void setDesired(const Frame& desired);
  bool hasDesired() const { return !desired_.image.empty(); }
  // ROI mode (METHOD.md section 7; the method's params say roi and the desired frame carries the target box): the
  // tracking gives every frame its box, detecting afresh at the start and after the alignment roll. A frame without
  // a box is a fault ("roi_lost: ..."): zero command, and it counts towards the no-matches stop. Null: off.
  void setRoiTracking(std::unique_ptr<RoiTracking> tracking) { roi_ = std::move(tracking); }
  // Starts a run on the next frame (Error without a desired image); a running run is restarted.
  void start();
  void stop(const std::string& reason);  // ends the run: zero commands from now on
  void reset();                          // back to Idle

  // One frame that passed frameProblem(), with its intrinsics and time stamp t (seconds).
  LiveOutput step(const Frame& frame, const CameraIntrinsics& camera, double t);
  // A fault seen outside the method (watchdog, bad input): zero command; the ramp-in restarts when frames return.
  // t: when the zero is sent, on the frames' clock; a roll or grasp step commanded before counts as executed until
  // then (not further: the arm stops, and the grasp must not descend more than it measured).
  LiveOutput fault(const std::string& reason, double t);

  const LiveReport& report() const { return report_; }
  const ServoMethod& method() const { return *method_; }
  bool running() const;
  // The multi-rate loop: a computation is in flight and has not ended (its result is taken on the next frame).
  bool computing() const;

 private:
  LiveOutput beginRun(const Frame& frame, const CameraIntrinsics& camera);
  LiveOutput roll();
  LiveOutput servo(const Frame& frame, const CameraIntrinsics& camera, double t);
  LiveOutput servoMultiRate(const Frame& frame, const CameraIntrinsics& camera, double t);
  // The law, the stop rules and the grasp start on one frame's matches (both loops). `failed`: this frame counts
  // towards the no-matches stop; `counts`: it is a method result (the multi-rate loop's frames between refreshes
  // are not).
  LiveOutput command(const Frame& frame, double t, const Correspondences& matches, bool tracked,
                     const std::string& roi_fault, bool counts, bool failed);
  void controlFor(const CameraIntrinsics& camera, double t);
  void drain();  // waits for the multi-rate computation in flight, dropping its result
  void launch(const Frame& frame, int64_t id);
  LiveOutput grasp(double t);
  LiveOutput zero(const std::string& fault);

  // The frame with the tracked box (ROI mode), or the reason it has none.
  std::optional<Frame> withRoi(const Frame& frame, std::string& why);

  std::unique_ptr<ServoMethod> method_;
  std::unique_ptr<RoiTracking> roi_;
  LiveServoConfig config_;
  CommandFilter filter_;
  Frame desired_;
  std::optional<IbvsController> control_;
  CameraIntrinsics camera_;
  ConvergenceMonitor monitor_;
  std::optional<GraspSequence> grasp_;
  LiveReport report_;
  bool pending_start_ = false;
  bool ramp_pending_ = true;  // restart the ramp at the next servo frame (run start, after a fault)
  double roll_target_ = 0, roll_done_ = 0, last_t_ = 0, last_dt_ = 0, last_wz_ = 0;
  bool have_last_t_ = false;

  // The multi-rate loop. The worker alone calls the method while a computation is in flight; this thread waits for
  // it (drain) before it touches the method again (a new run's setDesired and alignment).
  struct Refresh {
    MethodStep step;
    double compute_s = 0;
  };
  std::optional<MatchTracker> tracker_;
  int64_t frame_id_ = 0, in_flight_frame_ = -1;
  std::deque<std::pair<int64_t, double>> frame_times_;  // (frame id, t) from the oldest frame still needed
  // Last member: destroyed first, so that its destructor, which waits for the worker, runs while the method lives.
  std::future<Refresh> in_flight_;
};

}  // namespace artvs
