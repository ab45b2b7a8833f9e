#include "artvs/benchmark/tracking_benchmark.h"

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <optional>
#include <set>
#include <sstream>

#include "artvs/core/error.h"
#include "artvs/core/random.h"
#include "artvs/core/timer.h"
#include "artvs/roi/roi_box.h"
#include "artvs/roi/roi_tracking.h"
#include "artvs/simulation/poses.h"
#include "artvs/simulation/scene.h"

namespace artvs {
namespace {

Pose interpolate(const Pose& a, const Pose& b, double s) {
  Pose p = Pose::Identity();
  p.linear() = Eigen::Quaterniond(a.linear()).slerp(s, Eigen::Quaterniond(b.linear())).toRotationMatrix();
  p.translation() = (1 - s) * a.translation() + s * b.translation();
  return p;
}

// Smooth random motion about the desired pose: per axis a sum of two sines of random phase, 6 cm and 12 deg of
// amplitude (30 deg about the optical axis), over the instance's frames.
std::vector<Pose> wanderPath(const Pose& centre, int frames, Rng& rng) {
  struct Wave {
    double amplitude, frequency, phase;
  };
  std::vector<std::vector<Wave>> waves(6);
  const double amplitudes[6] = {0.06, 0.06, 0.04, 12 * M_PI / 180, 12 * M_PI / 180, 30 * M_PI / 180};
  for (int axis = 0; axis < 6; ++axis)
    for (int k = 0; k < 2; ++k)
      waves[static_cast<size_t>(axis)].push_back(
          {amplitudes[axis] / 2, rng.uniform(0.3, 1.2), rng.uniform(0, 2 * M_PI)});
  std::vector<Pose> path;
  for (int f = 0; f < frames; ++f) {
    const double t = static_cast<double>(f) / std::max(1, frames - 1);
    double v[6];
    for (int axis = 0; axis < 6; ++axis) {
      v[axis] = 0;
      for (const Wave& w : waves[static_cast<size_t>(axis)])
        v[axis] += w.amplitude * std::sin(2 * M_PI * w.frequency * t + w.phase);
    }
    // In the camera frame: move, tilt about x and y, roll about the optical axis.
    Pose delta = Pose::Identity();
    delta.translation() = Eigen::Vector3d(v[0], v[1], v[2]);
    delta.linear() =
        (Eigen::AngleAxisd(v[3], Eigen::Vector3d::UnitX()) * Eigen::AngleAxisd(v[4], Eigen::Vector3d::UnitY()) *
         Eigen::AngleAxisd(v[5], Eigen::Vector3d::UnitZ()))
            .toRotationMatrix();
    path.push_back(centre * delta);
  }
  return path;
}

// Eases from the start to the goal as a servo run does: fast at first, slower near the goal (1 - (1 - t)^2).
std::vector<Pose> approachPath(const Pose& start, const Pose& goal, int frames) {
  std::vector<Pose> path;
  for (int f = 0; f < frames; ++f) {
    const double t = static_cast<double>(f) / std::max(1, frames - 1);
    path.push_back(interpolate(start, goal, 1 - (1 - t) * (1 - t)));
  }
  return path;
}

class OracleDetector : public TargetDetector {
 public:
  explicit OracleDetector(std::function<cv::Rect2d()> truth) : truth_(std::move(truth)) {}
  std::string name() const override { return "oracle"; }
  std::vector<Detection> detect(const cv::Mat&, const std::string&) override {
    const cv::Rect2d box = truth_();
    if (box.area() <= 0) return {};
    return {{box, 1.0, {}}};
  }

 private:
  std::function<cv::Rect2d()> truth_;
};

// Counts the time spent detecting, so that the trackers' own time can be told apart.
class TimedDetector : public TargetDetector {
 public:
  explicit TimedDetector(std::shared_ptr<TargetDetector> inner) : inner_(std::move(inner)) {}
  std::string name() const override { return inner_->name(); }
  std::vector<Detection> detect(const cv::Mat& frame, const std::string& prompt) override {
    Stopwatch clock;
    auto out = inner_->detect(frame, prompt);
    seconds += clock.seconds();
    ++calls;
    return out;
  }
  double seconds = 0;
  int calls = 0;

 private:
  std::shared_ptr<TargetDetector> inner_;
};

// One detector shared by a detector's tracker rows: the rows see the same frame, so the first row's detection is
// every row's (the detectors are deterministic); the instance loop starts each frame afresh.
class SharedFrameDetector : public TargetDetector {
 public:
  explicit SharedFrameDetector(std::shared_ptr<TargetDetector> inner) : inner_(std::move(inner)) {}
  std::string name() const override { return inner_->name(); }
  void beginFrame() { cached_.reset(); }
  std::vector<Detection> detect(const cv::Mat& frame, const std::string& prompt) override {
    if (!cached_) cached_ = inner_->detect(frame, prompt);
    return *cached_;
  }

 private:
  std::shared_ptr<TargetDetector> inner_;
  std::optional<std::vector<Detection>> cached_;
};

struct Row {
  std::string tracker, detector;
  std::unique_ptr<RoiTracking> tracking;
  std::shared_ptr<TimedDetector> detector_timing;
  double total_s = 0;
  std::vector<double> iou, dice;
  int lost = 0;
};

}  // namespace

DetectorFactory oracleDetectorFactory() {
  return [](const std::string& name, const ClutteredFrame&, int,
            std::function<cv::Rect2d()> truth) -> std::shared_ptr<TargetDetector> {
    if (name == "oracle") return std::make_shared<OracleDetector>(std::move(truth));
    throw Error("tracking benchmark: unknown detector '" + name + "'");
  };
}

TrackingInstance trackingInstance(const TrackingBenchConfig& config, int index) {
  if (index < 0) throw Error("tracking benchmark: negative instance index");
  if (config.frames < 2) throw Error("tracking benchmark: at least 2 frames per instance");
  TrackingInstance inst;
  inst.index = index;
  inst.scene_seed = config.seed * 1000003ULL + static_cast<uint64_t>(index);
  const Pose goal = desiredCameraPose();
  if (index % 2 == 0) {
    inst.path = "approach";
    // The benchmark's initial poses, every 5th of the 500 in turn.
    static const std::vector<InitialPose> poses = sampleInitialPoses();
    inst.wMc = approachPath(poses[static_cast<size_t>((index / 2) * 5 % 500)].wMc, goal, config.frames);
  } else {
    inst.path = "wander";
    Rng rng = Rng::forStream(inst.scene_seed, 2601);
    inst.wMc = wanderPath(goal, config.frames, rng);
  }
  return inst;
}

std::vector<nlohmann::json> runTrackingInstance(const TrackingBenchConfig& config, int index,
                                                const DetectorFactory& detectors) {
  const TrackingInstance inst = trackingInstance(config, index);
  const ClutteredRenderer renderer(makeClutteredScene(inst.scene_seed, config.clutter), simulationCamera());
  const int target = renderer.scene().target;
  const ClutteredFrame desired = renderer.render(desiredCameraPose());
  ClutteredFrame frame;
  std::vector<Row> rows;
  std::vector<std::shared_ptr<SharedFrameDetector>> shared;
  for (const std::string& d : config.detectors) {
    shared.push_back(std::make_shared<SharedFrameDetector>(
        detectors(d, desired, target, [&frame, target] { return frame.boxes[static_cast<size_t>(target)]; })));
    for (const std::string& t : config.trackers) {
      Row row;
      row.tracker = t;
      row.detector = d;
      row.detector_timing = std::make_shared<TimedDetector>(shared.back());
      row.tracking = std::make_unique<RoiTracking>(makeBoxTracker(parseTrackerKind(t)), row.detector_timing);
      rows.push_back(std::move(row));
    }
  }
  int scored = 0;
  for (const Pose& wMc : inst.wMc) {
    frame = renderer.render(wMc);
    for (const auto& d : shared) d->beginFrame();
    const cv::Rect2d truth = frame.boxes[static_cast<size_t>(target)];
    const bool visible = truth.area() > 0;
    scored += visible ? 1 : 0;
    for (Row& row : rows) {
      Stopwatch clock;
      const RoiUpdate u = row.tracking->update(frame.image);
      row.total_s += clock.seconds();
      if (!u.box) ++row.lost;
      if (!visible) continue;  // a frame without the target is not scored
      row.iou.push_back(u.box ? boxIou(*u.box, truth) : 0.0);
      row.dice.push_back(u.box ? boxDice(*u.box, truth) : 0.0);
    }
  }
  std::vector<nlohmann::json> out;
  for (const Row& row : rows) {
    const double tracker_s = row.total_s - row.detector_timing->seconds;
    out.push_back({{"instance", index},
                   {"seed", config.seed},
                   {"path", inst.path},
                   {"scene_seed", inst.scene_seed},
                   {"tracker", row.tracker},
                   {"detector", row.detector},
                   {"frames", config.frames},
                   {"scored_frames", scored},
                   {"iou", row.iou},
                   {"dice", row.dice},
                   {"lost_frames", row.lost},
                   {"redetections", row.tracking->redetections()},
                   {"detector_calls", row.detector_timing->calls},
                   {"detector_s", row.detector_timing->seconds},
                   {"tracker_s", tracker_s},
                   {"image", {frame.image.cols, frame.image.rows}}});
  }
  return out;
}

std::vector<nlohmann::json> runTrackingBenchmark(const TrackingBenchConfig& config, const DetectorFactory& detectors) {
  if (config.instances < 1 || config.first < 0) throw Error("tracking benchmark: instances must be positive");
  std::set<int> done;
  std::vector<nlohmann::json> records;
  if (config.resume && !config.out_path.empty() && std::filesystem::exists(config.out_path)) {
    std::ifstream in(config.out_path);
    std::string line;
    while (std::getline(in, line)) {
      if (line.empty()) continue;
      const auto j = nlohmann::json::parse(line, nullptr, false);
      if (j.is_discarded() || !j.contains("instance")) continue;  // a line cut by a stopped run
      if (j.value("seed", uint64_t{0}) == config.seed) done.insert(j["instance"].get<int>());
    }
  }
  std::ofstream file;
  if (!config.out_path.empty()) {
    const auto parent = std::filesystem::path(config.out_path).parent_path();
    if (!parent.empty()) std::filesystem::create_directories(parent);
    file.open(config.out_path, std::ios::app);
    if (!file) throw Error("cannot open output file " + config.out_path);
  }
  const bool tty = isatty(STDERR_FILENO);
  Stopwatch total;
  int ran = 0, todo = 0;
  for (int i = config.first; i < config.first + config.instances; ++i) todo += done.count(i) ? 0 : 1;
  for (int i = config.first; i < config.first + config.instances; ++i) {
    if (done.count(i)) continue;
    for (nlohmann::json& r : runTrackingInstance(config, i, detectors)) {
      (file.is_open() ? static_cast<std::ostream&>(file) : std::cout) << r.dump() << '\n';
      records.push_back(std::move(r));
    }
    if (file.is_open()) file.flush();
    ++ran;
    if (config.progress) {
      const double eta = total.seconds() / ran * (todo - ran);
      std::fprintf(stderr, "%s[%d/%d] tracking instance %d | eta %.0f s%s", tty ? "\r\033[K" : "", ran, todo, i, eta,
                   tty ? "" : "\n");
      std::fflush(stderr);
    }
  }
  if (config.progress && tty) std::fprintf(stderr, "\n");
  if (config.out_path.empty()) return records;
  // The table covers the whole file: earlier runs' instances too.
  std::vector<nlohmann::json> all;
  std::ifstream in(config.out_path);
  std::string line;
  while (std::getline(in, line)) {
    const auto j = nlohmann::json::parse(line, nullptr, false);
    if (!j.is_discarded() && j.contains("tracker") && j.value("seed", uint64_t{0}) == config.seed) all.push_back(j);
  }
  return all;
}

std::string trackingTable(const std::vector<nlohmann::json>& records) {
  struct Acc {
    double iou = 0, iou2 = 0, dice = 0, dice2 = 0, tracker_s = 0;
    long n = 0, frames = 0, lost = 0, redetections = 0, instances = 0;
    std::set<int> seen;
  };
  std::map<std::pair<std::string, std::string>, Acc> rows;
  std::vector<std::pair<std::string, std::string>> order;
  for (const auto& r : records) {
    const auto key = std::make_pair(r.at("detector").get<std::string>(), r.at("tracker").get<std::string>());
    if (!rows.count(key)) order.push_back(key);
    Acc& a = rows[key];
    if (!a.seen.insert(r.at("instance").get<int>()).second) continue;  // a repeated instance counts once
    for (double v : r.at("iou").get<std::vector<double>>()) a.iou += v, a.iou2 += v * v, ++a.n;
    for (double v : r.at("dice").get<std::vector<double>>()) a.dice += v, a.dice2 += v * v;
    a.tracker_s += r.at("tracker_s").get<double>();
    a.frames += r.at("frames").get<long>();
    a.lost += r.at("lost_frames").get<long>();
    a.redetections += r.at("redetections").get<long>();
    ++a.instances;
  }
  std::ostringstream out;
  out << "| Detector | Tracker | Instances | Scored frames | IoU | Dice | Lost frames | Re-detections / instance | "
         "Tracker FPS |\n|---|---|---|---|---|---|---|---|---|\n";
  char buf[512];
  for (const auto& key : order) {
    const Acc& a = rows[key];
    const double n = std::max<double>(1, static_cast<double>(a.n));
    const double mi = a.iou / n, md = a.dice / n;
    const double si = std::sqrt(std::max(0.0, a.iou2 / n - mi * mi)),
                 sd = std::sqrt(std::max(0.0, a.dice2 / n - md * md));
    std::snprintf(buf, sizeof buf, "| %s | %s | %ld | %ld | %.3f +- %.3f | %.3f +- %.3f | %ld | %.2f | %.1f |\n",
                  key.first.c_str(), key.second.c_str(), a.instances, a.n, mi, si, md, sd, a.lost,
                  static_cast<double>(a.redetections) / std::max<long>(1, a.instances),
                  a.tracker_s > 0 ? static_cast<double>(a.frames) / a.tracker_s : 0.0);
    out << buf;
  }
  return out.str();
}

}  // namespace artvs
