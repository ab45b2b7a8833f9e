// artvs sim: simulated servoing trials on the poster scene, one JSON line per trial.
#include <array>
#include <iostream>
#include <string>
#include <vector>

#include "artvs/benchmark/sim_settings.h"
#include "artvs/core/error.h"
#include "artvs/simulation/oracle_method.h"
#include "artvs/simulation/scene.h"
#include "commands.h"

namespace artvs::cli {

namespace {

// --dry-run: opens what the run would open (poster, backbone) and prints, as one JSON object, where its trials go and
// which it would run, so that a campaign can check a line and count its trials before anything is queued.
nlohmann::json simPlan(const SimRunConfig& c) {
  validate(c);
  if (c.resume && c.out_path.empty()) throw Error("--resume needs --out");
  const PosterScene scene = loadPosterScene(c.poster);
  const MethodFactory factory(c.method, simulationMethods(scene, simulationCamera()));
  const std::string label = c.label.empty() ? c.method.method : c.label;
  const std::vector<int> selected = selectTrialIndices(c);
  nlohmann::json j;
  j["label"] = label;
  j["method"] = c.method.method;
  j["seed"] = c.seed;
  j["poster"] = recordedPoster(c);
  j["perturbed"] = c.perturb;
  j["clock"] = c.trial.clock.toString();
  j["out"] = c.out_path;
  if (!c.video_path.empty()) j["video"] = c.video_path;
  j["shard"] = {c.shard_index, c.shard_count};
  j["selected"] = selected;
  if (c.resume) j["remaining"] = trialsNotYetRecorded(selected, c.out_path, label, c.seed, recordedPoster(c));
  return j;
}

}  // namespace

void addSimCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("sim", "Run simulated servoing trials (the paper's benchmark protocol)");
  auto preset = std::make_shared<std::string>();
  auto flags = std::make_shared<std::vector<std::pair<std::string, CLI::Option*>>>();
  auto values = std::make_shared<std::map<std::string, std::string>>();
  auto indices = std::make_shared<std::vector<int>>();
  auto video = std::make_shared<std::string>();
  cmd->add_option("--config", *preset, "YAML preset (configs/*.yaml); flags override it")->check(CLI::ExistingFile);
  for (const auto& [key, help] : simSettingKeys()) {
    std::string flag = "--" + key;
    for (auto& ch : flag)
      if (ch == '_') ch = '-';
    if (key == "perturb" || key == "binning" || key == "resume") continue;  // boolean switches below
    if (key == "index") {
      flags->emplace_back(key, cmd->add_option("--index", *indices, "run only these trial indices (replay)"));
      continue;
    }
    flags->emplace_back(key, cmd->add_option(flag, (*values)[key], help));
  }
  // Not a setting: a preset or a ROS node has no use for it (the nodes run their own loop).
  cmd->add_option("--video", *video,
                  "write a video (.mp4) of the one selected trial: desired | current with the matches | the "
                  "error curve so far, one frame per iteration");
  auto switches = std::make_shared<std::array<bool, 5>>();  // perturb, no-binning, quiet, resume, dry-run
  cmd->add_flag("--perturb", (*switches)[0], "perturb the current images' texture");
  cmd->add_flag("--no-binning", (*switches)[1], "disable the 3x3 descriptor binning");
  cmd->add_flag("--quiet", (*switches)[2], "no progress output");
  cmd->add_flag("--resume", (*switches)[3], "skip trials the --out file already holds (same label and seed)");
  cmd->add_flag("--dry-run", (*switches)[4],
                "check the options, poster and backbone, print the trials the run selects (JSON) and exit");
  // The callback owns every shared_ptr that CLI11 writes into (flags included), so they outlive parsing.
  cmd->callback([preset, flags, values, indices, video, switches] {
    SimSettings s;
    if (!preset->empty()) s = loadSimSettingsYaml(*preset);
    for (const auto& [key, opt] : *flags)
      if (opt->count() && key != "index") s[key] = (*values)[key];
    if ((*switches)[0]) s["perturb"] = "true";
    if ((*switches)[1]) s["binning"] = "false";
    if ((*switches)[3]) s["resume"] = "true";
    SimRunConfig config = simRunConfigFrom(s);
    if (!indices->empty()) config.indices = *indices;
    config.video_path = *video;
    if (!indices->empty() || !video->empty()) validate(config);
    config.progress = !(*switches)[2];
    announcePrecision(config.method, s.count("precision") > 0);
    if ((*switches)[4]) {
      std::cout << simPlan(config).dump() << '\n';
      return;
    }
    const SimRunSummary sum = runSimulation(config);
    std::cerr << "sim: " << sum.converged << "/" << sum.trials << " converged, " << sum.iterations << " iterations, "
              << (sum.compute_s > 0 ? static_cast<double>(sum.iterations) / sum.compute_s : 0.0) << " effective FPS\n";
  });
}

}  // namespace artvs::cli
