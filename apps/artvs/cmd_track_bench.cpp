// artvs track-bench: the ROI tracking benchmark (trackers x detectors over cluttered-scene instances) -> JSONL and
// a markdown table.
#include <fstream>
#include <iostream>
#include <sstream>

#include "artvs/benchmark/tracking_benchmark.h"
#include "artvs/core/error.h"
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
  cmd->add_option("--detectors", o->detectors, "comma-separated: oracle (the exact box)");
  cmd->add_option("--out", o->config.out_path, "JSONL output (appended); default standard output");
  cmd->add_flag("--resume", o->config.resume, "skip the instances --out already holds");
  cmd->add_option("--table", o->table, "write the markdown table here too");
  cmd->add_flag("!--no-progress", o->config.progress, "no progress lines on standard error");
  cmd->callback([o] {
    o->config.trackers = splitList(o->trackers);
    o->config.detectors = splitList(o->detectors);
    if (o->config.trackers.empty() || o->config.detectors.empty())
      throw Error("track-bench: give at least one tracker and one detector");
    const auto records = runTrackingBenchmark(o->config, oracleDetectorFactory());
    const std::string table = trackingTable(records);
    (o->config.out_path.empty() ? std::cerr : std::cout) << table;
    if (!o->table.empty()) {
      std::ofstream f(o->table);
      if (!(f << table)) throw Error("cannot write " + o->table);
    }
  });
}

}  // namespace artvs::cli
