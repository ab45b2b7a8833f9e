// artvs sim: simulated servoing trials on the poster scene, one JSON line per trial.
#include <array>
#include <iostream>

#include "artvs/benchmark/sim_settings.h"
#include "commands.h"

namespace artvs::cli {

void addSimCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("sim", "Run simulated servoing trials (the paper's benchmark protocol)");
  auto preset = std::make_shared<std::string>();
  auto flags = std::make_shared<std::vector<std::pair<std::string, CLI::Option*>>>();
  auto values = std::make_shared<std::map<std::string, std::string>>();
  auto indices = std::make_shared<std::vector<int>>();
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
  auto switches = std::make_shared<std::array<bool, 4>>();  // perturb, no-binning, quiet, resume
  cmd->add_flag("--perturb", (*switches)[0], "perturb the current images' texture");
  cmd->add_flag("--no-binning", (*switches)[1], "disable the 3x3 descriptor binning");
  cmd->add_flag("--quiet", (*switches)[2], "no progress output");
  cmd->add_flag("--resume", (*switches)[3], "skip trials the --out file already holds (same label and seed)");
  // The callback owns every shared_ptr that CLI11 writes into (flags included), so they outlive parsing.
  cmd->callback([preset, flags, values, indices, switches] {
    SimSettings s;
    if (!preset->empty()) s = loadSimSettingsYaml(*preset);
    for (const auto& [key, opt] : *flags)
      if (opt->count() && key != "index") s[key] = (*values)[key];
    if ((*switches)[0]) s["perturb"] = "true";
    if ((*switches)[1]) s["binning"] = "false";
    if ((*switches)[3]) s["resume"] = "true";
    SimRunConfig config = simRunConfigFrom(s);
    if (!indices->empty()) {
      config.indices = *indices;
      validate(config);
    }
    config.progress = !(*switches)[2];
    const SimRunSummary sum = runSimulation(config);
    std::cerr << "sim: " << sum.converged << "/" << sum.trials << " converged, " << sum.iterations << " iterations, "
              << (sum.compute_s > 0 ? static_cast<double>(sum.iterations) / sum.compute_s : 0.0) << " effective FPS\n";
  });
}

}  // namespace artvs::cli
