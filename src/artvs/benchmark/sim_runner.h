#pragma once
// The simulation benchmark: poses x one method x one condition -> one JSON object per trial (JSONL), with progress.
// Any single trial can be replayed alone from (seed, index).
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "artvs/servoing/method_factory.h"
#include "artvs/simulation/cluttered_scene.h"
#include "artvs/simulation/grasp_trial.h"
#include "artvs/simulation/perturbation.h"
#include "artvs/simulation/poses.h"
#include "artvs/simulation/renderer.h"
#include "artvs/simulation/scene.h"
#include "artvs/simulation/trial.h"

namespace artvs {

struct SimRunConfig {
  MethodConfig method = [] {  // the simulator's default method is the oracle
    MethodConfig m;
    m.method = "oracle";
    return m;
  }();
  std::string label;         // row name in reports (default: the method name)
  int trials = 500;          // N: size of the pose set (the set depends on N)
  int first = 0;             // > 0: only the first M poses of the N
  int stride = 1;            // keep every S-th pose
  std::vector<int> indices;  // non-empty: exactly these trial indices (replay)
  bool perturb = false;
  PerturbationParams perturbation;
  uint64_t seed = 0;
  std::string poster;  // empty: the default poster
  // "poster" (SIMULATION.md) or "cluttered": per trial its own cluttered scene (seed, index), the target among
  // distractors (cluttered_scene.h).
  // "tabletop" (issue 42): per trial a 3D tabletop scene (tabletop_scene.h): the desired view shows the category's
  // reference instance from its grasp view, the run the test instance moved (clutter.moved_distractors: the
  // distractors too) under a varied light; a converged run ends with the grasp, judged by geometry.
  std::string scene = "poster";
  ClutterParams clutter;
  TabletopParams tabletop;  // category, background, distractors (its instance is the reference's, 0)
  int test_instance = 0;    // tabletop: 0 instance level (the reference, moved); 1-5 category level
  GraspTrialParams grasp;
  // ROI mode (METHOD.md section 7; method.vit.roi): the desired frame's target box and mask are the scene's exact
  // ones (what the paper's segmenter gives), the current frames' boxes come from this tracker and detector.
  std::string roi_tracker = "csrt";
  std::string roi_detector = "builtin";  // builtin (feature_detector.h)
  TrialConfig trial;
  int shard_index = 0, shard_count = 1;
  std::string out_path;   // JSONL file; empty: standard output
  bool resume = false;    // skip the trials out_path already holds (same label, seed and poster)
  std::string trace_dir;  // non-empty: one CSV trace per trial there
  // Non-empty: a video of the run there (run_video.h); the run must select exactly one trial.
  std::string video_path;
  bool progress = true;
};

// The trial indices a run visits, after first / stride / explicit indices / sharding.
std::vector<int> selectTrialIndices(const SimRunConfig& config);

// `indices` less those whose trial `path` already records under `label`, `seed` and `poster` (nothing when `path`
// does not exist yet): a long run that was stopped continues where it ended.
std::vector<int> trialsNotYetRecorded(const std::vector<int>& indices, const std::string& path,
                                      const std::string& label, uint64_t seed, const std::string& poster);

// The poster path a trial record names: the configured one, or the default poster's.
std::string recordedPoster(const SimRunConfig& config);

// The generators of trial `index`: one for the perturbation, one for the method.
uint64_t perturbationSeed(uint64_t run_seed, int index);
uint64_t methodSeed(uint64_t run_seed, int index);

nlohmann::json trialToJson(const TrialResult& result, const SimRunConfig& config, double peak_rss_mb);

// What a run's trials share, built once: the pose set, the scene and its clean renderer, the desired frame and the
// method factory. Then any trial of the run by its index, set up as `artvs sim --index I` sets it up (its own
// perturbed texture and method seed), so a record replays alone.
class SimTrials {
 public:
  // Validates the configuration; loads poster and backbones. `camera`: the benchmark's unless a caller (the ROS
  // camera node at another resolution) renders at another.
  explicit SimTrials(const SimRunConfig& config, const CameraIntrinsics& camera = simulationCamera());
  SimTrials(const SimTrials&) = delete;  // the renderer and the oracle refer to the scene held here
  SimTrials& operator=(const SimTrials&) = delete;
  // Index and perturbed filled in; `observe` sees every iteration (runTrial).
  TrialResult run(int index, const IterationObserver& observe = {}) const;
  // What run(index) servoes on, for a caller that runs the loop itself (the ROS camera node): the renderer of the
  // trial's (perturbed) texture, its initial pose and the method's seed.
  struct Setup {
    std::shared_ptr<const Renderer> renderer;
    Pose initial_wMc;
    uint64_t method_seed = 0;
  };
  Setup setup(int index) const;  // the poster scene only
  // The cluttered scene of trial `index` (its own seed).
  uint64_t clutterSeed(int index) const;
  const Frame& desired() const { return desired_; }
  const Pose& desiredPose() const { return desired_wMc_; }
  const CameraIntrinsics& camera() const { return camera_; }
  // The trial's JSONL record, under the run's label (the method's name when unset), with the peak RSS so far.
  nlohmann::json record(const TrialResult& result) const;
  bool cluttered() const { return config_.scene == "cluttered"; }
  bool tabletop() const { return config_.scene == "tabletop"; }
  const SimRunConfig& config() const { return config_; }

 private:
  TrialResult runCluttered(int index, const IterationObserver& observe) const;
  TrialResult runTabletop(int index, const IterationObserver& observe) const;

  SimRunConfig config_;  // label filled in
  std::vector<InitialPose> poses_;
  PosterScene scene_;
  CameraIntrinsics camera_;
  Pose desired_wMc_;
  std::shared_ptr<const Renderer> clean_;
  Frame desired_;
  MethodFactory factory_;
};

struct SimRunSummary {
  int trials = 0, converged = 0;
  double compute_s = 0;
  long iterations = 0;
};

// Runs every selected trial in order, writing each JSON line as soon as the trial ends.
SimRunSummary runSimulation(const SimRunConfig& config);

// Checks a configuration for impossible values; throws Error naming the option.
void validate(const SimRunConfig& config);

}  // namespace artvs
