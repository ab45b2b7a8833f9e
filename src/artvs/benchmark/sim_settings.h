#pragma once
// Named settings of a simulation run, shared by YAML presets (configs/*.yaml) and command-line flags: every key is
// applied or rejected with an error, so a preset never silently lies.
#include <map>
#include <string>
#include <vector>

#include "artvs/benchmark/sim_runner.h"

namespace artvs {

using SimSettings = std::map<std::string, std::string>;

// The keys a preset or the command line may set, with a one-line description each.
const std::vector<std::pair<std::string, std::string>>& simSettingKeys();

// Reads a flat YAML mapping of scalars; unknown keys and non-scalar values are an Error naming them.
SimSettings loadSimSettingsYaml(const std::string& path);

// Applies settings in order over the defaults; invalid values are an Error naming the key.
SimRunConfig simRunConfigFrom(const SimSettings& settings);

}  // namespace artvs
