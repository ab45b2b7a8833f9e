// artvs track-bench: the ROI tracking benchmark (trackers x detectors over cluttered-scene instances) -> JSONL and
// a markdown table.
#include <fstream>
#include <iostream>
#include <sstream>

#include <unistd.h>

#include <filesystem>

#include <opencv2/imgcodecs.hpp>

#include "artvs/benchmark/tracking_benchmark.h"
#include "artvs/core/error.h"
#include "artvs/roi/external_detector.h"
#include "artvs/roi/feature_detector.h"
#include "commands.h"

namespace artvs::cli {

namespace {

std::vector<std::string> splitList(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream in(s);
  std::string item;
  while (std::getline(in, item, ','))
    if (!item.empty()) out.push_back(item);
  return out;
}

// The rows' detectors: oracle (the exact box), builtin (the feature detector shown the desired view's target) and
// external (the same detector served by a second process, `artvs detect --serve`, over the detector protocol).
// runTrackingInstance asks for one per instance and name; its tracker rows share it.
DetectorFactory benchDetectors(const std::string& work_dir) {
  return [=](const std::string& name, const ClutteredFrame& desired, int target,
             std::function<cv::Rect2d()> truth) -> std::shared_ptr<TargetDetector> {
    if (name == "oracle") return oracleDetectorFactory()(name, desired, target, std::move(truth));
    const cv::Mat mask = desired.mask(target);
    if (name == "builtin") return std::make_shared<BuiltinTargetDetector>(desired.image, mask);
    if (name == "external") {
      std::filesystem::create_directories(work_dir);
      const std::string image = work_dir + "/desired.png", mask_path = work_dir + "/mask.png";
      if (!cv::imwrite(image, desired.image) || !cv::imwrite(mask_path, mask))
        throw Error("track-bench: cannot write the desired view into " + work_dir);
      ExternalDetectorParams p;
      p.argv = {std::filesystem::read_symlink("/proc/self/exe").string(),
                "detect",
                "--serve",
                "--reference",
                image,
                "--mask",
                mask_path};
      return std::make_shared<ExternalDetector>(p);
    }
    throw Error("track-bench: unknown detector '" + name + "' (oracle, builtin, external)");
  };
}

struct TrackBenchOptions {
  TrackingBenchConfig config;
  std::string trackers = "csrt,kcf,mil,flow", detectors = "oracle";
  std::string table;
};

}  // namespace

void addTrackBenchCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("track-bench",
                                 "ROI tracking benchmark: trackers x detectors over cluttered-scene instances "
                                 "(IoU, Dice, tracker frames/s) -> JSONL and a markdown table");
  auto o = std::make_shared<TrackBenchOptions>();
  cmd->add_option("--instances", o->config.instances, "tracking instances (default 100)");
  cmd->add_option("--first", o->config.first, "first instance index (default 0)");
  cmd->add_option("--frames", o->config.frames, "frames per instance (default 40)");
  cmd->add_option("--seed", o->config.seed, "run seed: scenes and wander paths (default 0)");
  cmd->add_option("--trackers", o->trackers, "comma-separated: csrt, kcf, mil, flow");
  cmd->add_option(
      "--detectors", o->detectors,
      "comma-separated: oracle (the exact box), builtin (features), external (builtin served by a second process)");
  cmd->add_option("--out", o->config.out_path, "JSONL output (appended); default standard output");
  cmd->add_flag("--resume", o->config.resume, "skip the instances --out already holds");
  cmd->add_option("--table", o->table, "write the markdown table here too");
  cmd->add_flag("!--no-progress", o->config.progress, "no progress lines on standard error");
  cmd->callback([o] {
    o->config.trackers = splitList(o->trackers);
    o->config.detectors = splitList(o->detectors);
    if (o->config.trackers.empty() || o->config.detectors.empty())
      throw Error("track-bench: give at least one tracker and one detector");
    const std::string work =
        (std::filesystem::temp_directory_path() / ("artvs-track-bench-" + std::to_string(getpid()))).string();
    const auto records = runTrackingBenchmark(o->config, benchDetectors(work));
    std::filesystem::remove_all(work);
    const std::string table = trackingTable(records);
    (o->config.out_path.empty() ? std::cerr : std::cout) << table;
    if (!o->table.empty()) {
      std::ofstream f(o->table);
      if (!(f << table)) throw Error("cannot write " + o->table);
    }
  });
}

}  // namespace artvs::cli
