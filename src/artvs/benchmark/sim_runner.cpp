#include "artvs/benchmark/sim_runner.h"

#include <opencv2/imgproc.hpp>

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>
#include <set>

#include "artvs/benchmark/report.h"
#include "artvs/benchmark/run_video.h"
#include "artvs/core/error.h"
#include "artvs/core/memory.h"
#include "artvs/core/random.h"
#include "artvs/core/timer.h"
#include "artvs/engine/machine_precision.h"
#include "artvs/roi/box_tracker.h"
#include "artvs/roi/feature_detector.h"
#include "artvs/simulation/mesh_renderer.h"
#include "artvs/simulation/oracle_method.h"
#include "artvs/simulation/poses.h"
#include "artvs/simulation/scene.h"
#include "artvs/simulation/tabletop_scene.h"

namespace artvs {

void validate(const SimRunConfig& c) {
  if (c.trials <= 0 || c.trials % 4 != 0)
    throw Error("--trials must be a positive multiple of 4 (got " + std::to_string(c.trials) + ")");
  if (c.first < 0 || c.first > c.trials) throw Error("--first must lie in [0, trials]");
  if (c.stride < 1) throw Error("--stride must be at least 1");
  if (c.shard_count < 1 || c.shard_index < 0 || c.shard_index >= c.shard_count)
    throw Error("--shard must be I/N with 0 <= I < N");
  for (int i : c.indices)
    if (i < 0 || i >= c.trials) throw Error("trial index " + std::to_string(i) + " outside [0, trials)");
  if (c.trial.max_iterations < 1) throw Error("--max-iterations must be at least 1");
  if (c.scene != "poster" && c.scene != "cluttered" && c.scene != "tabletop")
    throw Error("--scene must be poster, cluttered or tabletop, got '" + c.scene + "'");
  if (c.scene != "poster" && (c.perturb || c.method.method == "oracle"))
    throw Error("--scene " + c.scene + ": no --perturb and no oracle method (both belong to the poster scene)");
  if (c.test_instance < 0 || c.test_instance > 5) throw Error("--tabletop-instance must be 0-5 (0: the reference)");
  if (c.tabletop.distractors < 0 || c.tabletop.distractors > 8) throw Error("--tabletop-distractors must be 0-8");
  if (c.method.vit.roi && !isVitMethod(c.method.method)) throw Error("--roi applies to vitvs and artvs");
  if (c.method.vit.roi) {
    parseTrackerKind(c.roi_tracker);
    if (c.roi_detector != "builtin") throw Error("--roi-detector must be builtin, got '" + c.roi_detector + "'");
  }
  if (c.trial.loop == TrialConfig::Loop::MultiRate) {
    if (c.trial.clock.mode != SimClock::Mode::Camera)
      throw Error("--loop multirate needs the camera clock (--clock camera or camera:F)");
    if (c.method.vit.roi) throw Error("--loop multirate does not run the ROI mode yet");
    if (c.trial.tracking.min_points < 1) throw Error("--track-min-points must be at least 1");
    if (!(c.trial.tracking.lk.max_fb_error_px > 0)) throw Error("--track-fb-error must be positive");
  }
  if (!(c.trial.ibvs.ema_alpha > 0 && c.trial.ibvs.ema_alpha <= 1)) throw Error("--ema-alpha must lie in (0, 1]");
  // One video shows one run: several trials in one file would read as one long run.
  if (!c.video_path.empty() && selectTrialIndices(c).size() != 1)
    throw Error("--video records one trial: select exactly one (--index I); this run selects " +
                std::to_string(selectTrialIndices(c).size()));
  // The oracle is the simulator's own; checked here without its scene (validate does not build anything).
  validate(c.method, simulationMethods(PosterScene{}, CameraIntrinsics{}));
}

std::vector<int> selectTrialIndices(const SimRunConfig& c) {
  std::vector<int> base;
  if (!c.indices.empty()) {
    base = c.indices;
  } else {
    const int end = c.first > 0 ? c.first : c.trials;
    for (int i = 0; i < end; i += c.stride) base.push_back(i);
  }
  std::vector<int> out;
  for (size_t k = 0; k < base.size(); ++k)
    if (static_cast<int>(k % static_cast<size_t>(c.shard_count)) == c.shard_index) out.push_back(base[k]);
  return out;
}

uint64_t perturbationSeed(uint64_t run_seed, int index) {
  return Rng::forStream(run_seed, 2 * static_cast<uint64_t>(index)).next();
}
uint64_t methodSeed(uint64_t run_seed, int index) {
  return Rng::forStream(run_seed, 2 * static_cast<uint64_t>(index) + 1).next();
}

std::string recordedPoster(const SimRunConfig& c) { return c.poster.empty() ? defaultPosterPath() : c.poster; }

nlohmann::json trialToJson(const TrialResult& r, const SimRunConfig& c, double peak_rss_mb) {
  nlohmann::json j;
  j["index"] = r.index;
  j["method"] = c.method.method;
  j["label"] = c.label.empty() ? c.method.method : c.label;
  j["perturbed"] = c.perturb;
  j["overflow"] = c.perturbation.overflow == Overflow::Wrap ? "wrap" : "clip";
  j["clock"] = c.trial.clock.toString();
  if (c.trial.clock.mode == SimClock::Mode::Camera) {  // absent for the other clocks (every older record)
    if (c.trial.clock.cost_s >= 0) j["method_cost"] = c.trial.clock.cost_s;
    else j["method_cost"] = "measured";
    if (c.trial.clock.coarse_cost_s >= 0) j["coarse_cost"] = c.trial.clock.coarse_cost_s;  // absent: method_cost
    j["sim_time_s"] = r.sim_time_s;
    j["goal_time_s"] = r.goal_time_s;
    j["latency_s"] = r.latency_s;
    j["frames"] = r.frames;
    if (c.trial.loop == TrialConfig::Loop::MultiRate) {  // absent: the synchronous loop (every older record)
      j["loop"] = "multirate";
      j["refreshes"] = r.refreshes;
      j["refresh_failures"] = r.refresh_failures;
      j["refresh_age_s"] = r.refresh_age_s;
      j["tracked_points"] = r.tracked_points;
      j["carry_s"] = r.carry_s;
    }
  }
  if (c.trial.ibvs.ema_alpha != IbvsParams{}.ema_alpha) j["ema_alpha"] = c.trial.ibvs.ema_alpha;  // absent: 0.8
  if (c.trial.ibvs.robust) j["robust_control"] = true;  // absent: the paper's plain law (every older record)
  if (c.trial.ibvs.robust && c.trial.ibvs.robust_residual != RobustResidual::Error)
    j["robust_residual"] = robustResidualName(c.trial.ibvs.robust_residual);  // absent: error, as before
  j["poster"] = recordedPoster(c);
  if (c.scene == "cluttered") {
    j["scene"] = c.scene;
    j["clutter_objects"] = c.clutter.objects;
    j["clutter_moved"] = c.clutter.moved_distractors;
  } else if (c.scene == "tabletop") {
    j["scene"] = c.scene;
    j["tabletop_category"] = categoryName(c.tabletop.category);
    j["tabletop_background"] = backgroundName(c.tabletop.background);
    j["tabletop_instance"] = c.test_instance;
    j["tabletop_distractors"] = c.tabletop.distractors;
    j["clutter_moved"] = c.clutter.moved_distractors;
    if (r.grasp) {
      j["grasp_success"] = r.grasp->success;
      j["grasp_reason"] = r.grasp->reason;
      j["grasp_yaw_deg"] = r.grasp->yaw_error_deg;
      j["grasp_axial_m"] = r.grasp->axial_m;
      j["grasp_lateral_m"] = r.grasp->lateral_m;
      j["grasp_tip_height_m"] = r.grasp->tip_height_m;
      j["grasp_descent_m"] = r.grasp_descent_m;
      j["grasp_median_depth_m"] = r.grasp_median_depth_m;
    }
  }
  j["seed"] = c.seed;
  j["trials"] = c.trials;
  j["converged"] = r.converged;
  j["stop_reason"] = r.stop_reason;
  j["iterations"] = r.iterations;
  j["et0_cm"] = r.et0_cm;
  j["er0_deg"] = r.er0_deg;
  j["et_cm"] = r.et_cm;
  j["er_deg"] = r.er_deg;
  j["rotation_deg"] = r.rotation_deg;
  if (r.ideal_rotation_deg >= 0) j["ideal_rotation_deg"] = r.ideal_rotation_deg;
  const bool rescored = c.method.vit.align_rescore > 0;
  if (r.alignment) {
    j["residual_roll_deg"] = r.residual_roll_deg;
    j["align_spacing_deg"] = r.alignment->spacing;
    j["align_refinement_deg"] = r.alignment->refinement;
    if (c.method.vit.align_rectify) j["align_tilt_deg"] = r.alignment->rectified_tilt;  // absent: off
    nlohmann::json candidates = nlohmann::json::array();
    for (const RotationCandidate& k : r.alignment->candidates) {
      candidates.push_back({{"angle", k.angle}, {"score", k.score}, {"buddies", k.buddies}, {"refined", k.refined}});
      if (rescored) candidates.back()["refined_score"] = k.refined_score;  // absent: off (every older record)
    }
    j["align_candidates"] = std::move(candidates);
  }
  j["switch_iteration"] = r.switch_iteration;
  if (c.method.method == "artvs" && c.method.vit.coarse_fallback_size > 0) {  // absent: off (every older record)
    j["coarse_fallback_size"] = c.method.vit.coarse_fallback_size;
    j["coarse_fallback_after"] = c.method.vit.coarse_fallback_after;
    j["fallback_iteration"] = r.fallback_iteration;
  }
  j["skipped_iterations"] = r.skipped_iterations;
  j["compute_s"] = r.compute_s;
  j["detect_s"] = r.detect_s;
  j["match_s"] = r.match_s;
  j["control_s"] = r.control_s;
  j["align_s"] = r.align_s;
  j["peak_rss_mb"] = peak_rss_mb;
  if (isVitMethod(c.method.method)) {
    j["backbone"] = c.method.backbone;
    if (usesVitEngine(c.method))  // absent for the built-in backbones (f32 only, every older record)
      j["precision"] = precisionName(c.method.backbone_options.precision);
    if (c.method.method == "artvs") j["tiled_backbone"] = tiledBackboneFor(c.method);
    j["tau"] = c.method.vit.tau;
    if (c.method.vit.tile_schedule) {  // absent: every tile every pass (every older record)
      j["tile_schedule"] = true;
      j["tile_share"] = c.method.vit.tile_schedule_params.share;  // absent: 1/6 and 10 (the first records)
      j["tile_full_every"] = c.method.vit.tile_schedule_params.full_every;
      j["tiled_steps"] = r.tiled_steps;
      j["mean_tiles"] = r.tiled_steps > 0 ? static_cast<double>(r.tiles_computed) / r.tiled_steps : 0.0;
    }
    j["align_score"] = alignmentScoreName(c.method.vit.align_score);
    j["align_refine"] = c.method.vit.align_refine;
    j["align_spacing"] = c.method.vit.align_spacing;
    j["align_size"] = c.method.vit.align_size;
    if (rescored) j["align_rescore"] = c.method.vit.align_rescore;  // absent: off
    if (c.method.vit.align_rectify) j["align_rectify"] = true;      // absent: off
    j["match_filter"] = matchFilterName(c.method.vit.match_filter);
    if (c.method.vit.tiled_filter != MatchFilter::None) {  // absent: none (every older record)
      j["tiled_filter"] = matchFilterName(c.method.vit.tiled_filter);
      j["tiled_filter_tolerance"] = c.method.vit.tiled_filter_tolerance;
    }
    j["refine_matches"] = c.method.vit.refine_matches;
    j["grid"] = c.method.vit.grid;
    j["roi"] = c.method.vit.roi;
    if (c.method.vit.roi) {
      j["roi_tracker"] = c.roi_tracker;
      j["roi_current_padding"] = c.method.vit.roi_current_padding;
      j["roi_detector"] = c.roi_detector;
      j["roi_lost_iterations"] = r.roi_lost_iterations;
      j["roi_redetections"] = r.roi_redetections;
      j["track_s"] = r.track_s;
    }
  }
  return j;
}

namespace {

void writeTrace(const std::string& dir, const TrialResult& r) {
  std::filesystem::create_directories(dir);
  const std::string path = dir + "/trial_" + std::to_string(r.index) + ".csv";
  std::ofstream out(path);
  if (!out) throw Error("cannot write trace " + path);
  // The camera clock adds when each command was computed and when it acted (the other clocks' traces as before).
  const bool camera = !r.trace.empty() && r.trace.front().frame >= 0;
  out << "iteration,et_cm,er_deg,vx,vy,vz,wx,wy,wz,matches,candidates,phase,mean_px,compute_s,correct"
      << (camera ? ",frame,frame_t,arrival_t,source_frame,tiles\n" : "\n");
  for (const auto& t : r.trace) {
    out << t.iteration << ',' << t.et_cm << ',' << t.er_deg;
    for (int i = 0; i < 6; ++i) out << ',' << t.command[i];
    out << ',' << t.matches << ',' << t.candidates << ',' << t.phase << ',' << t.mean_px << ',' << t.compute_s << ','
        << t.correct;
    if (camera)
      out << ',' << t.frame << ',' << t.frame_t << ',' << t.arrival_t << ',' << t.source_frame << ',' << t.tiles;
    out << '\n';
  }
}

std::string formatDuration(double s) {
  char buf[32];
  const int t = static_cast<int>(s);
  std::snprintf(buf, sizeof buf, "%dh%02dm%02ds", t / 3600, (t / 60) % 60, t % 60);
  return buf;
}

}  // namespace

std::vector<int> trialsNotYetRecorded(const std::vector<int>& indices, const std::string& path,
                                      const std::string& label, uint64_t seed, const std::string& poster) {
  if (!std::filesystem::exists(path)) return indices;
  std::set<int> done;
  for (const nlohmann::json& r : readTrialRecords({path})) {
    // Records written before the poster was recorded count for any poster.
    const bool same_poster = !r.contains("poster") || r["poster"].get<std::string>() == poster;
    if (r.value("label", "") == label && r.value("seed", uint64_t{0}) == seed && same_poster)
      done.insert(r.value("index", -1));
  }
  std::vector<int> left;
  for (const int i : indices)
    if (!done.count(i)) left.push_back(i);
  return left;
}

namespace {

PoseSamplerParams poseSetOf(const SimRunConfig& config) {
  PoseSamplerParams pp;
  pp.count = config.trials;
  return pp;
}

SimRunConfig withLabel(SimRunConfig config) {
  validate(config);
  // A simulated run's rule (the settings alone may turn the ROI mode on for a robot or a script).
  if (config.method.vit.roi && config.scene == "poster")
    throw Error("--roi needs --scene cluttered or tabletop (the simulator knows the target's box there)");
  if (config.label.empty()) config.label = config.method.method;
  return config;
}

}  // namespace

SimTrials::SimTrials(const SimRunConfig& config, const CameraIntrinsics& camera)
    : config_(withLabel(config)),
      poses_(sampleInitialPoses(poseSetOf(config_))),
      scene_(loadPosterScene(config_.poster)),
      camera_(camera),
      desired_wMc_(desiredCameraPose()),
      clean_(std::make_shared<const Renderer>(scene_, camera_)),
      desired_([this] {
        RenderedFrame d = clean_->render(desired_wMc_);
        Frame f{d.image, d.depth, desired_wMc_};
        f.camera = camera_;
        return f;
      }()),
      factory_(config_.method, simulationMethods(scene_, camera_)) {}

SimTrials::Setup SimTrials::setup(int index) const {
  if (index < 0 || index >= static_cast<int>(poses_.size()))
    throw Error("trial index " + std::to_string(index) + " outside [0, trials)");
  Setup s{clean_, poses_[static_cast<size_t>(index)].wMc, methodSeed(config_.seed, index)};
  if (config_.perturb) {
    Rng rng(perturbationSeed(config_.seed, index));
    PosterScene p = scene_;
    p.texture = perturbTexture(scene_.texture, rng, config_.perturbation);
    s.renderer = std::make_shared<const Renderer>(p, camera_);
  }
  return s;
}

uint64_t SimTrials::clutterSeed(int index) const {
  return Rng::forStream(config_.seed, 1000000 + static_cast<uint64_t>(index)).next();
}

TrialResult SimTrials::runCluttered(int index, const IterationObserver& observe) const {
  if (index < 0 || index >= static_cast<int>(poses_.size()))
    throw Error("trial index " + std::to_string(index) + " outside [0, trials)");
  const uint64_t seed = clutterSeed(index);
  const ClutteredRenderer renderer(makeClutteredScene(seed, config_.clutter), camera_);
  const int target = renderer.scene().target;
  const ClutteredFrame d = renderer.render(desired_wMc_);
  // The run's frames: the same scene, or the distractors moved since the desired view was taken.
  std::optional<ClutteredRenderer> moved;
  if (config_.clutter.moved_distractors)
    moved.emplace(rearrangeDistractors(renderer.scene(), seed, config_.clutter), camera_);
  Frame desired(d.image, d.depth, desired_wMc_);
  std::unique_ptr<RoiTracking> tracking;
  if (config_.method.vit.roi) {
    desired.roi = d.boxes[static_cast<size_t>(target)];
    desired.roi_mask = d.mask(target);
    // The built-in detector, shown the desired view's target; it finds it again after a loss.
    const auto detector = std::make_shared<BuiltinTargetDetector>(d.image, desired.roi_mask);
    tracking = std::make_unique<RoiTracking>(makeBoxTracker(parseTrackerKind(config_.roi_tracker)), detector);
  }
  const std::unique_ptr<ServoMethod> method = factory_.make();
  TrialResult r =
      runTrial(*method, desired, desired_wMc_, moved ? *moved : renderer, poses_[static_cast<size_t>(index)].wMc,
               methodSeed(config_.seed, index), config_.trial, tracking.get(), observe);
  r.index = index;
  return r;
}

TrialResult SimTrials::runTabletop(int index, const IterationObserver& observe) const {
  if (index < 0 || index >= static_cast<int>(poses_.size()))
    throw Error("trial index " + std::to_string(index) + " outside [0, trials)");
  const uint64_t seed = clutterSeed(index);
  TabletopParams params = config_.tabletop;
  params.instance = 0;  // the desired view shows the reference
  const TabletopScene reference = makeTabletopScene(seed, params);
  TabletopScene run = withTestObject(reference, config_.test_instance, seed, config_.grasp.target_shift,
                                     config_.grasp.target_yaw_deg, params);
  if (config_.clutter.moved_distractors) run = moveDistractors(run, seed, params);
  // The goal: the grasp view, at the benchmark's height, relative to the object wherever it now lies; the start:
  // the benchmark pose's displacement from the benchmark's desired pose, applied to that goal.
  const Pose desired_view = graspViewPose(reference.objects[0], reference.table_z, desired_wMc_.translation().z());
  const Pose goal = run.objects[0].grasp.wMo * reference.objects[0].grasp.wMo.inverse() * desired_view;
  const Pose initial = goal * desired_wMc_.inverse() * poses_[static_cast<size_t>(index)].wMc;
  const MeshRenderer desired_renderer(sceneMeshes(reference), camera_, {128, 128, 128}, reference.lighting);
  RenderedFrame d;
  desired_renderer.render(desired_view, d);
  Frame desired(d.image, d.depth, desired_view);
  desired.camera = camera_;
  const cv::Mat target_mask = d.mask == reference.objects[0].mesh.object_id;
  const cv::Rect target_box = cv::boundingRect(target_mask);
  std::unique_ptr<RoiTracking> tracking;
  if (config_.method.vit.roi) {
    desired.roi = cv::Rect2d(target_box);
    desired.roi_mask = target_mask;
    const auto detector = std::make_shared<BuiltinTargetDetector>(d.image, target_mask);
    tracking = std::make_unique<RoiTracking>(makeBoxTracker(parseTrackerKind(config_.roi_tracker)), detector);
  }
  const MeshRenderer run_renderer(sceneMeshes(run), camera_, {128, 128, 128}, varyLighting(run.lighting, seed));
  const std::unique_ptr<ServoMethod> method = factory_.make();
  TrialResult r = runTrial(*method, desired, goal, run_renderer, initial, methodSeed(config_.seed, index),
                           config_.trial, tracking.get(), observe);
  r.index = index;
  // The grasp, once the servo settled by its own stop rules (what a robot knows), from where it ended, with the
  // target's median depth inside the goal view's target box. A run that did not settle tries no grasp.
  const bool settled =
      r.stop_reason == "converged_pose" || r.stop_reason == "converged_pixels" || r.stop_reason == "velocity_settled";
  GraspJudgement not_tried;
  not_tried.reason = "servo_" + r.stop_reason;
  r.grasp = not_tried;
  if (settled) {
    RenderedFrame last;
    run_renderer.render(r.final_wMc, last);
    const GraspOutcome g = graspFrom(r.final_wMc, last.depth, target_box, run, config_.grasp);
    r.grasp = g.judgement;
    r.grasp_descent_m = g.descent_m;
    r.grasp_median_depth_m = g.median_depth_m;
  }
  return r;
}

TrialResult SimTrials::run(int index, const IterationObserver& observe) const {
  if (cluttered()) return runCluttered(index, observe);
  if (tabletop()) return runTabletop(index, observe);
  const Setup s = setup(index);
  const std::unique_ptr<ServoMethod> method = factory_.make();
  TrialResult r = runTrial(*method, desired_, desired_wMc_, *s.renderer, s.initial_wMc, s.method_seed, config_.trial,
                           nullptr, observe);
  r.index = index;
  r.perturbed = config_.perturb;
  return r;
}

nlohmann::json SimTrials::record(const TrialResult& result) const {
  return trialToJson(result, config_, static_cast<double>(peakResidentBytes()) / (1024.0 * 1024.0));
}

SimRunSummary runSimulation(const SimRunConfig& config) {
  validate(config);
  SimRunConfig with_label = config;
  if (with_label.label.empty()) with_label.label = config.method.method;
  std::vector<int> indices = selectTrialIndices(config);
  if (config.resume) {
    if (config.out_path.empty()) throw Error("--resume needs --out");
    const size_t selected = indices.size();
    indices = trialsNotYetRecorded(indices, config.out_path, with_label.label, config.seed, recordedPoster(config));
    if (config.progress)
      std::fprintf(stderr, "resume: %zu of %zu trials already in %s\n", selected - indices.size(), selected,
                   config.out_path.c_str());
  }
  if (!config.video_path.empty() && indices.empty())
    throw Error("--video: the selected trial is already in " + config.out_path + " (--resume): nothing to record");
  const SimTrials trials(config);
  // Opened before the trial runs, so that an unwritable path or a missing codec fails at once.
  std::optional<RunVideoWriter> video;
  if (!config.video_path.empty())
    video.emplace(config.video_path, cv::Size(trials.camera().width, trials.camera().height),
                  with_label.label + ", trial " + std::to_string(indices.front()));

  std::ofstream file;
  std::ostream* out = &std::cout;
  if (!config.out_path.empty()) {
    const auto parent = std::filesystem::path(config.out_path).parent_path();
    if (!parent.empty()) std::filesystem::create_directories(parent);
    file.open(config.out_path, std::ios::app);
    if (!file) throw Error("cannot open output file " + config.out_path);
    out = &file;
  }
  const bool tty = isatty(STDERR_FILENO);
  SimRunSummary summary;
  Stopwatch total;
  for (size_t k = 0; k < indices.size(); ++k) {
    const int index = indices[k];
    const TrialResult r = video ? trials.run(index, [&](const IterationView& v) { video->add(v); }) : trials.run(index);
    *out << trials.record(r).dump() << '\n';
    out->flush();
    if (!config.trace_dir.empty()) writeTrace(config.trace_dir, r);
    ++summary.trials;
    summary.converged += r.converged ? 1 : 0;
    summary.compute_s += r.compute_s;
    summary.iterations += r.iterations;
    if (config.progress) {
      const double elapsed = total.seconds();
      const double eta = elapsed / static_cast<double>(k + 1) * static_cast<double>(indices.size() - k - 1);
      std::fprintf(stderr,
                   "%s[%zu/%zu] trial %d %s: %s after %d it, et %.2f cm, er %.2f deg | converged %d/%d | eta %s%s",
                   tty ? "\r\033[K" : "", k + 1, indices.size(), index, with_label.label.c_str(),
                   r.converged ? "converged" : r.stop_reason.c_str(), r.iterations, r.et_cm, r.er_deg,
                   summary.converged, summary.trials, formatDuration(eta).c_str(), tty ? "" : "\n");
      std::fflush(stderr);
    }
  }
  if (config.progress && tty) std::fprintf(stderr, "\n");
  if (video && config.progress)
    std::fprintf(stderr, "video: %d frames of %dx%d -> %s\n", video->frames(), video->frameSize().width,
                 video->frameSize().height, config.video_path.c_str());
  return summary;
}

}  // namespace artvs
