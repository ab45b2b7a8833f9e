#pragma once
// The ROI tracking benchmark (issue 26, the paper's tracking table): trackers x detectors over tracking instances,
// each a cluttered scene (its own seed) seen along a camera path: "approach" paths ease from a benchmark initial
// pose to the desired pose as a servo run does, "wander" paths move smoothly at random around the desired pose.
// Every frame's predicted box is scored against the target's exact visible box (IoU, Dice); the trackers' time per
// frame at 1440 x 1080 gives their frames/s.
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "artvs/roi/target_detector.h"
#include "artvs/simulation/cluttered_scene.h"

namespace artvs {

struct TrackingBenchConfig {
  int instances = 100;
  int first = 0;    // instances first .. first + instances - 1
  int frames = 40;  // per instance, the first included
  uint64_t seed = 0;
  std::vector<std::string> trackers{"csrt", "kcf", "mil", "flow"};
  std::vector<std::string> detectors{"oracle", "builtin"};
  ClutterParams clutter;
  std::string out_path;  // JSONL, one record per instance x tracker x detector; empty: standard output
  bool resume = false;   // skip the instances out_path already holds (same seed)
  bool progress = true;
};

// The camera path of instance `index` ("approach" for even indices, "wander" for odd) and its scene seed.
struct TrackingInstance {
  int index = 0;
  std::string path;  // "approach" or "wander"
  uint64_t scene_seed = 0;
  std::vector<Pose> wMc;  // one pose per frame
};
TrackingInstance trackingInstance(const TrackingBenchConfig& config, int index);

// The detector of a row, built for one instance from the desired view of its scene. `truth` gives the target's
// exact visible box of the frame being detected in (the "oracle" row: the tracker's own limit, no detector error).
using DetectorFactory = std::function<std::shared_ptr<TargetDetector>(
    const std::string& name, const ClutteredFrame& desired, int target, std::function<cv::Rect2d()> truth)>;
// "oracle" only; callers add the built-in or an external detector.
DetectorFactory oracleDetectorFactory();

// Runs one instance for every tracker x detector; one record each.
std::vector<nlohmann::json> runTrackingInstance(const TrackingBenchConfig& config, int index,
                                                const DetectorFactory& detectors);

// Runs the instances (appending to out_path, resumable) and returns every record of out_path (or of this run).
std::vector<nlohmann::json> runTrackingBenchmark(const TrackingBenchConfig& config, const DetectorFactory& detectors);

// A markdown table: per tracker x detector, IoU and Dice over all scored frames (mean +- std), lost frames,
// re-detections per instance and the trackers' frames/s.
std::string trackingTable(const std::vector<nlohmann::json>& records);

}  // namespace artvs
