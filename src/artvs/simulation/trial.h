#pragma once
// One simulated servoing trial (SIMULATION.md "Time" and "Ending a trial and judging it"): render -> method ->
// IBVS law -> integrate the camera pose -> judge, until convergence, divergence or the iteration cap.
// A trial is a value: build it, run it, discard it; nothing carries over to the next one.
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "artvs/roi/roi_tracking.h"
#include "artvs/servoing/convergence.h"
#include "artvs/servoing/ibvs.h"
#include "artvs/servoing/match_tracking.h"
#include "artvs/servoing/servo_method.h"
#include "artvs/simulation/clock.h"
#include "artvs/simulation/grasp_geometry.h"
#include "artvs/simulation/renderer.h"

namespace artvs {

struct TrialConfig {
  int max_iterations = 1500;
  SimClock clock;
  // Synchronous: the law runs once per method result (today's loop, as a robot that waits for the method runs it).
  // MultiRate (camera clock only; docs/camera-rate.md): the method computes back to back on the newest frame, its
  // matches are carried to every frame by point tracking, and the law runs on every frame.
  enum class Loop { Synchronous, MultiRate };
  Loop loop = Loop::Synchronous;
  MatchTrackingParams tracking;  // MultiRate
  IbvsParams ibvs;
  bool rotation_alignment = true;  // used when the method offers it
  bool record_trace = false;
  // Judging rules.
  double divergence_factor = 3.0;     // et > factor * et0 -> diverged
  int early_stop_after = 300;         // early stops only after this many iterations
  int pose_settled_iterations = 50;   // et < 0.1 cm and er < 0.1 deg for this many iterations
  int pixel_settled_iterations = 10;  // mean feature error <= 0.5 px for this many iterations
  int velocity_settled_iterations = 100;
  double velocity_settled = 1e-4;     // every component of the command below this
  int max_consecutive_failures = 10;  // iterations without enough matches -> abort

  StopRules stopRules() const {  // the rules a live run applies too (convergence.h)
    return {early_stop_after, pixel_settled_iterations, 0.5, velocity_settled_iterations,
            velocity_settled, max_consecutive_failures};
  }
};

struct IterationTrace {
  int iteration = 0;
  double et_cm = 0, er_deg = 0;
  Twist command = Twist::Zero();
  int matches = 0, candidates = 0;
  int phase = 0;
  double mean_px = 0;
  double compute_s = 0;
  int correct = 0;  // matches within kCorrectMatchPx of their ground-truth counterpart (countCorrectMatches)
  // Camera clock: the frame the command was computed on, its capture time and the command's arrival time.
  int frame = -1;
  double frame_t = 0, arrival_t = 0;
  // Multi-rate loop: the frame of the refresh behind this command (-1: none yet).
  int source_frame = -1;
  // Camera clock, ART-VS tiled phase: tiles the latest computation encoded (scheduled: fewer than the grid's; 0 in
  // the coarse phase).
  int tiles = 0;
};

// What one iteration saw, for an observer that draws it (the video of a run, benchmark/run_video.h): the goal image,
// the current image the method ran on, the matches the law ran on (the multi-rate loop: the tracked ones) and the
// iteration's trace row. Valid during the call only.
struct IterationView {
  const cv::Mat& desired;
  const cv::Mat& current;
  const Correspondences& matches;
  const IterationTrace& trace;
};
using IterationObserver = std::function<void(const IterationView&)>;

struct TrialResult {
  int index = 0;
  std::string method;
  bool perturbed = false;
  bool converged = false;
  std::string stop_reason;  // converged_pose, converged_pixels, velocity_settled, max_iterations, diverged, no_matches
  int iterations = 0;
  double et0_cm = 0, er0_deg = 0;     // of the sampled pose, before rotation alignment
  double et_cm = 0, er_deg = 0;       // final
  Pose final_wMc = Pose::Identity();  // the camera where the trial ended (the grasp descends from it)
  // Tabletop scenes (issue 42): the grasp after the run, judged by geometry; reason servo_<stop_reason> when the servo
  // did not settle by its own stop rules (no grasp is tried), and the descent it made.
  std::optional<GraspJudgement> grasp;
  double grasp_descent_m = 0, grasp_median_depth_m = -1;
  double rotation_deg = 0;      // chosen alignment angle a (the camera rolled by -a)
  int ideal_rotation_deg = -1;  // the right quarter turn a (idealRotationDeg); -1 when the method does not align
  std::optional<RotationAlignment> alignment;  // the method's candidates, scores and spacing, when it aligned
  double residual_roll_deg = 0;  // after the roll by -a (residualRollDeg); meaningful when `alignment` is set
  int switch_iteration = -1;     // first tiled iteration, -1 if never
  int fallback_iteration = -1;   // ART-VS: first coarse iteration at coarse_fallback_size, -1 if never
  int skipped_iterations = 0;    // iterations with a zero command (too few matches)
  int tiled_steps = 0, tiles_computed = 0;  // ART-VS: method steps in the tiled phase, tiles encoded in them
  double compute_s = 0;                     // method + control time over all iterations (rendering excluded)
  double detect_s = 0, match_s = 0, control_s = 0;
  double align_s = 0;
  double track_s = 0;           // ROI tracking (tracker and re-detection), part of compute_s
  int roi_lost_iterations = 0;  // ROI mode: iterations without a box (zero command)
  int roi_redetections = 0;     // ROI mode: re-detections after a loss
  // Simulated time (every clock): the trial's end, and the time from which the pose stayed within the success rule
  // (judgeConverged) until the end, -1 when it did not end converged: time-to-goal as the robot sees it.
  double sim_time_s = 0;
  double goal_time_s = -1;
  // Camera clock: mean age of the frame behind each command when the command arrives, and frames captured.
  double latency_s = 0;
  int frames = 0;
  // Multi-rate loop: method results taken, of them those that did not replace the tracked set (too few points),
  // the mean age of the refresh behind each command (from its frame's capture), the mean number of tracked points
  // the law ran on, and the tracking time (part of compute_s).
  int refreshes = 0, refresh_failures = 0;
  double refresh_age_s = 0, tracked_points = 0, carry_s = 0;
  std::vector<IterationTrace> trace;
};

// Runs one trial (config.loop picks the synchronous or the multi-rate loop). `desired` is the goal frame (rendered from
// the clean texture at the desired pose) and `current_renderer` renders the (possibly perturbed) scene. The method is
// set up here with `seed`. `roi`: the ROI mode's tracking (the method's params say roi, the desired frame carries the
// target box): it gives every current frame its box, detecting afresh after the alignment roll; a frame without one is
// a skipped iteration (zero command). Its time counts as compute time. `observe`, when set, sees every iteration
// after its step (outside the compute time).
TrialResult runTrial(ServoMethod& method, const Frame& desired, const Pose& desired_wMc,
                     const FrameRenderer& current_renderer, const Pose& initial_wMc, uint64_t seed,
                     const TrialConfig& config, RoiTracking* roi = nullptr, const IterationObserver& observe = {});

// The ground truth for rotation alignment: the a in {0, 90, 180, 270} for which the camera rolled by -a about
// its optical axis is closest (geodesic rotation error) to the desired pose.
int idealRotationDeg(const Pose& initial_wMc, const Pose& desired_wMc);

// The roll about the optical axis (degrees, in (-180, 180], positive like rollAboutOpticalAxis) that takes wMc
// closest to desired_wMc: the twist about z of the rotation between them (swing-twist decomposition). After a
// right alignment it is the residual roll; before alignment its negative is the continuous ideal angle a.
double residualRollDeg(const Pose& wMc, const Pose& desired_wMc);

// Rotation alignment's verdict: the residual roll lies within half the candidate spacing.
bool alignmentRight(double residual_roll_deg, double spacing_deg);

// How far (px) a match's desired point may lie from the ground truth and still count as correct.
inline constexpr double kCorrectMatchPx = 3.0;

// Ground truth the simulator knows and a method does not: the number of matches whose current point, lifted with
// its depth (the iteration's point features, built from `matches`) and projected into the desired camera, lands
// within kCorrectMatchPx of the match's desired point. Matches without a usable depth are not correct. Shows how
// many outliers a failing trial servoed on.
int countCorrectMatches(const PointFeatures& features, const Correspondences& matches, const Pose& current_wMc,
                        const Pose& desired_wMc, const CameraIntrinsics& camera);

// The success rule: not diverged and ((et/et0 < 0.1 and er/er0 < 0.1) or (et < 1 cm and er < 1 deg)).
bool judgeConverged(double et_cm, double er_deg, double et0_cm, double er0_deg);

}  // namespace artvs
