#include "artvs/simulation/trial.h"

#include <cmath>
#include <optional>

#include "artvs/core/error.h"
#include "artvs/core/geometry.h"
#include "artvs/core/timer.h"

namespace artvs {

bool judgeConverged(double et_cm, double er_deg, double et0_cm, double er0_deg) {
  const bool relative = et0_cm > 0 && er0_deg > 0 && et_cm / et0_cm < 0.1 && er_deg / er0_deg < 0.1;
  const bool absolute = et_cm < 1.0 && er_deg < 1.0;
  return relative || absolute;
}

namespace {

Frame renderFrame(const FrameRenderer& renderer, const Pose& wMc) {
  RenderedFrame r;
  renderer.render(wMc, r);
  Frame f{std::move(r.image), std::move(r.depth), wMc};
  f.camera = renderer.camera();
  return f;
}

}  // namespace

int countCorrectMatches(const PointFeatures& features, const Correspondences& matches, const Pose& current_wMc,
                        const Pose& desired_wMc, const CameraIntrinsics& camera) {
  const Pose dMc = desired_wMc.inverse() * current_wMc;
  int correct = 0;
  for (int i = 0; i < features.size(); ++i) {
    const Eigen::Vector3d in_current(features.x[i] * features.Z[i], features.y[i] * features.Z[i], features.Z[i]);
    const Eigen::Vector3d in_desired = dMc * in_current;
    if (in_desired.z() <= 0) continue;
    const Correspondence& m = matches[static_cast<size_t>(features.match_index[static_cast<size_t>(i)])];
    if ((camera.project(in_desired) - m.desired).norm() <= kCorrectMatchPx) ++correct;
  }
  return correct;
}

int idealRotationDeg(const Pose& initial_wMc, const Pose& desired_wMc) {
  int best = 0;
  double best_error = INFINITY;
  for (const int a : {0, 90, 180, 270}) {
    const double error = rotationErrorDeg(rollAboutOpticalAxis(initial_wMc, -a * M_PI / 180.0), desired_wMc);
    if (error < best_error) best = a, best_error = error;
  }
  return best;
}

double residualRollDeg(const Pose& wMc, const Pose& desired_wMc) {
  const Eigen::Quaterniond q(wMc.rotation().transpose() * desired_wMc.rotation());
  double deg = 2.0 * std::atan2(q.z(), q.w()) * 180.0 / M_PI;  // the twist about z; q and -q give the same wrap
  while (deg > 180) deg -= 360;
  while (deg <= -180) deg += 360;
  return deg;
}

bool alignmentRight(double residual_roll_deg, double spacing_deg) {
  return std::abs(residual_roll_deg) <= spacing_deg / 2 + 1e-9;
}

namespace {

// The result of a trial that ended after its loop: early stops are judged like every other ending (the reference
// marks them converged without checking).
void judgeEnd(TrialResult& res, const Pose& wMc, const Pose& desired_wMc, bool diverged) {
  res.final_wMc = wMc;
  if (res.iterations == 0) {
    res.et_cm = translationErrorCm(wMc, desired_wMc);
    res.er_deg = rotationErrorDeg(wMc, desired_wMc);
  }
  res.converged =
      !diverged && res.stop_reason != "no_matches" && judgeConverged(res.et_cm, res.er_deg, res.et0_cm, res.er0_deg);
  if (!res.converged) res.goal_time_s = -1;
}

// The pose after one more step of the loop: errors, time-to-goal. true when the trial diverged.
bool judgeStep(TrialResult& res, const Pose& wMc, const Pose& desired_wMc, const TrialConfig& config) {
  res.et_cm = translationErrorCm(wMc, desired_wMc);
  res.er_deg = rotationErrorDeg(wMc, desired_wMc);
  if (!judgeConverged(res.et_cm, res.er_deg, res.et0_cm, res.er0_deg)) res.goal_time_s = -1;
  else if (res.goal_time_s < 0) res.goal_time_s = res.sim_time_s;
  return res.et_cm > config.divergence_factor * res.et0_cm;
}

// The multi-rate loop (docs/camera-rate.md; RefreshSchedule, MatchTracker): frames at F Hz, the method back to back
// on the newest frame, its matches carried to every frame, the law on every frame. The law's own cost (tracking
// and control, about 2 ms: bench_match_tracking) is taken as zero, so that a given method cost replays exactly.
void runMultiRate(TrialResult& res, ServoMethod& method, const Frame& desired, const Pose& desired_wMc,
                  const FrameRenderer& current_renderer, Pose wMc, const TrialConfig& config,
                  const IterationObserver& observe) {
  IbvsController control(current_renderer.camera(), config.ibvs);
  MatchTracker tracker(config.tracking);
  RefreshSchedule schedule(config.clock.fps);
  RobotMotion robot(wMc);
  ConvergenceMonitor monitor(config.stopRules());
  // Two sets of buffers, alternating: frame j - 1 stays intact while frame j is rendered (a computation may start
  // on it), without a copy per frame.
  RenderedFrame buffers[2];
  Frame previous;        // frame j - 1, in the other buffers
  MethodStep in_flight;  // the result of the computation the schedule holds
  int pose_settled = 0, commands = 0;
  bool diverged = false;
  res.stop_reason = "max_iterations";
  const double fps = config.clock.fps;
  // Runs the method on `frame` for the computation that starts now; its cost is given or its compute time.
  auto compute = [&](const Frame& frame) {
    Stopwatch sw;
    in_flight = method.match(frame);
    const double method_s = sw.seconds();
    res.compute_s += method_s;
    res.detect_s += in_flight.detect_s;
    res.match_s += method_s - in_flight.detect_s;
    schedule.setCost(config.clock.cost(method_s, in_flight.phase == Phase::Coarse, in_flight.tileShare()));
    if (in_flight.phase == Phase::Tiled && res.switch_iteration < 0) res.switch_iteration = res.iterations;
    if (in_flight.phase == Phase::Tiled) ++res.tiled_steps, res.tiles_computed += in_flight.tiles;
    if (in_flight.coarse_fallback && res.fallback_iteration < 0) res.fallback_iteration = res.iterations;
  };
  // Takes the result due at frame j; false when the method failed too often in a row.
  auto take = [&](int j) {
    const auto due = schedule.resultAt(j);
    if (!due) return true;
    schedule.taken();
    ++res.refreshes;
    Stopwatch sw;
    const int kept = tracker.refresh(due->frame, in_flight.matches);
    res.carry_s += sw.seconds();
    const bool ok = kept >= config.tracking.min_points && kept >= config.ibvs.min_points;
    if (!ok) ++res.refresh_failures;
    return !monitor.tooManyFailures(ok);
  };
  for (int j = 0; j < config.max_iterations; ++j) {
    const double t = j / fps;
    wMc = robot.moveTo(t);
    RenderedFrame& rendered = buffers[j % 2];
    current_renderer.render(wMc, rendered);
    Frame frame{rendered.image, rendered.depth, wMc};
    Stopwatch sw;
    tracker.addFrame(j, frame.image);
    res.carry_s += sw.seconds();
    bool alive = take(j);
    if (alive) {
      if (const auto c = schedule.startAt(j)) {
        compute(c->frame == j ? frame : previous);
        tracker.keepFrom(c->frame);
        alive = take(j);  // a cost of zero: the result acts on this frame
      }
    }
    if (!alive) {
      res.stop_reason = "no_matches";
      break;
    }
    sw.restart();
    const PointFeatures features = control.features(tracker.matches(), frame.depth);
    const IbvsOutput out = control.update(features);
    const double control_s = sw.seconds();
    res.control_s += control_s;
    res.compute_s += control_s;
    robot.command(t, out.command);
    res.iterations = j + 1;
    res.frames = j + 1;
    if (!out.valid) ++res.skipped_iterations;
    if (tracker.sourceFrame() >= 0) {
      res.refresh_age_s += t - static_cast<double>(tracker.sourceFrame()) / fps;
      res.tracked_points += static_cast<double>(tracker.matches().size());
      ++commands;
    }
    res.sim_time_s = (j + 1) / fps;
    wMc = robot.poseAt(res.sim_time_s);  // judged at the next frame
    diverged = judgeStep(res, wMc, desired_wMc, config);
    const double mean_px = meanPixelError(tracker.matches());
    if (config.record_trace || observe) {
      res.trace.push_back({j, res.et_cm, res.er_deg, out.command, static_cast<int>(tracker.matches().size()),
                           in_flight.candidates, static_cast<int>(in_flight.phase), mean_px, control_s,
                           countCorrectMatches(features, tracker.matches(), *frame.ground_truth_wMc, desired_wMc,
                                               current_renderer.camera()),
                           j, t, t, static_cast<int>(tracker.sourceFrame()), in_flight.tiles});
      if (observe) observe({desired.image, frame.image, tracker.matches(), res.trace.back()});
      if (!config.record_trace) res.trace.pop_back();  // the row was for the observer only
    }
    if (diverged) {
      res.stop_reason = "diverged";
      break;
    }
    pose_settled = (res.et_cm < 0.1 && res.er_deg < 0.1) ? pose_settled + 1 : 0;
    if (j + 1 >= config.early_stop_after && pose_settled >= config.pose_settled_iterations) {
      res.stop_reason = "converged_pose";
      break;
    }
    // The law's stop rules, per frame; a frame without points (between a lost set and the next refresh) is not a
    // failure here: failures are the method's (take).
    if (const auto settled = monitor.settled(j + 1, out.valid, mean_px, out.command)) {
      res.stop_reason = *settled;
      break;
    }
    previous = frame;
  }
  if (commands > 0) {
    res.refresh_age_s /= commands;
    res.tracked_points /= commands;
  }
  judgeEnd(res, wMc, desired_wMc, diverged);
}

}  // namespace

TrialResult runTrial(ServoMethod& method, const Frame& desired, const Pose& desired_wMc,
                     const FrameRenderer& current_renderer, const Pose& initial_wMc, uint64_t seed,
                     const TrialConfig& config, RoiTracking* roi, const IterationObserver& observe) {
  TrialResult res;
  res.method = method.name();
  res.et0_cm = translationErrorCm(initial_wMc, desired_wMc);
  res.er0_deg = rotationErrorDeg(initial_wMc, desired_wMc);

  method.setDesired(desired, seed);
  IbvsController control(current_renderer.camera(), config.ibvs);
  Pose wMc = initial_wMc;

  // In-plane rotation alignment (METHOD.md section 4): in simulation an instantaneous roll by -a.
  if (roi) roi->reset();
  // The ROI of a frame from the tracking; false when the target is lost.
  auto trackRoi = [&](Frame& frame) {
    Stopwatch sw;
    const RoiUpdate u = roi->update(frame.image);
    res.track_s += sw.seconds();
    frame.roi = u.box;
    return u.box.has_value();
  };
  if (config.rotation_alignment) {
    Stopwatch sw;
    Frame first = renderFrame(current_renderer, wMc);
    // ROI mode: alignment compares the target crops, so it needs the first detection; without one it is skipped.
    const bool can_align = !roi || trackRoi(first);
    if (auto a = can_align ? method.alignRotation(first) : std::nullopt) {
      res.rotation_deg = a->angle;
      res.ideal_rotation_deg = idealRotationDeg(wMc, desired_wMc);
      wMc = rollAboutOpticalAxis(wMc, -a->angle * M_PI / 180.0);
      res.residual_roll_deg = residualRollDeg(wMc, desired_wMc);
      res.alignment = std::move(a);
    }
    if (roi) roi->reset();  // the roll moved the view: the loop detects afresh
    res.align_s = sw.seconds();
  }

  if (config.loop == TrialConfig::Loop::MultiRate) {
    if (config.clock.mode != SimClock::Mode::Camera) throw Error("the multi-rate loop needs the camera clock");
    if (roi) throw Error("the multi-rate loop does not run the ROI mode yet");
    runMultiRate(res, method, desired, desired_wMc, current_renderer, wMc, config, observe);
    return res;
  }
  // One set of image and depth buffers for the whole trial: the renderer overwrites them every iteration.
  RenderedFrame buffers;
  ConvergenceMonitor monitor(config.stopRules());
  int pose_settled = 0;
  bool diverged = false;
  res.stop_reason = "max_iterations";
  // Camera clock: the robot moves on while the method computes (alignment, before it, is instantaneous at t = 0).
  std::optional<CameraTimeline> timeline;
  if (config.clock.mode == SimClock::Mode::Camera) timeline.emplace(config.clock.fps, wMc);
  CameraTimeline::Slot slot;
  int delivered = 0;
  for (int it = 0; it < config.max_iterations; ++it) {
    if (timeline) {
      slot = timeline->nextSlot();
      wMc = slot.wMc;
    }
    current_renderer.render(wMc, buffers);
    Frame frame{buffers.image, buffers.depth, wMc};
    const double track_before = res.track_s;
    const bool tracked = !roi || trackRoi(frame);
    if (!tracked) ++res.roi_lost_iterations;
    Stopwatch sw;
    const MethodStep step = tracked ? method.match(frame) : MethodStep{};
    const double track_dt = res.track_s - track_before;
    const double method_s = sw.seconds() + track_dt;
    sw.restart();
    const PointFeatures features = control.features(step.matches, frame.depth);  // depth read once, here
    const IbvsOutput out = control.update(features);
    const double control_s = sw.seconds();
    const double compute_s = method_s + control_s;
    res.compute_s += compute_s;
    res.detect_s += step.detect_s;
    res.match_s += method_s - step.detect_s - track_dt;
    res.control_s += control_s;
    res.iterations = it + 1;
    if (step.phase == Phase::Tiled && res.switch_iteration < 0) res.switch_iteration = it;
    if (step.phase == Phase::Tiled) ++res.tiled_steps, res.tiles_computed += step.tiles;
    if (step.coarse_fallback && res.fallback_iteration < 0) res.fallback_iteration = it;

    if (!out.valid) ++res.skipped_iterations;
    if (monitor.tooManyFailures(out.valid)) {
      res.stop_reason = "no_matches";
      break;
    }
    double arrival = 0;
    if (timeline) {
      const double cost = config.clock.cost(compute_s, step.phase == Phase::Coarse, step.tileShare());
      arrival = slot.start + cost;
      timeline->deliver(out.command, cost);
      res.latency_s += arrival - slot.frame_time;
      ++delivered;
      res.frames = slot.frame + 1;
      res.sim_time_s = timeline->cycleEnd();
      wMc = timeline->poseAt(res.sim_time_s);  // judged when the next computation starts
    } else {
      const double dt = config.clock.step(compute_s);
      wMc = integrateBodyTwist(wMc, out.command, dt);
      res.sim_time_s += dt;
    }
    const bool far = judgeStep(res, wMc, desired_wMc, config);
    const double mean_px = meanPixelError(step.matches);
    if (config.record_trace || observe) {
      res.trace.push_back(
          {it, res.et_cm, res.er_deg, out.command, static_cast<int>(step.matches.size()), step.candidates,
           static_cast<int>(step.phase), mean_px, compute_s,
           countCorrectMatches(features, step.matches, *frame.ground_truth_wMc, desired_wMc, current_renderer.camera()),
           timeline ? slot.frame : -1, timeline ? slot.frame_time : 0.0, arrival, -1, step.tiles});
      if (observe) observe({desired.image, frame.image, step.matches, res.trace.back()});
      if (!config.record_trace) res.trace.pop_back();  // the row was for the observer only
    }
    if (far) {
      diverged = true;
      res.stop_reason = "diverged";
      break;
    }
    pose_settled = (res.et_cm < 0.1 && res.er_deg < 0.1) ? pose_settled + 1 : 0;
    const std::optional<std::string> settled = monitor.settled(it + 1, out.valid, mean_px, out.command);
    if (it + 1 >= config.early_stop_after && pose_settled >= config.pose_settled_iterations) {
      res.stop_reason = "converged_pose";
      break;
    }
    if (settled) {
      res.stop_reason = *settled;
      break;
    }
  }
  if (roi) res.roi_redetections = roi->redetections();
  judgeEnd(res, wMc, desired_wMc, diverged);
  if (delivered > 0) res.latency_s /= delivered;
  return res;
}

}  // namespace artvs
