#pragma once
// A node's parameters without a middleware: each transport says how a name is looked up (ROS 1's parameter server,
// `_name:=value` arguments, a ROS 2 parameters YAML file); the node reads them with the typed helpers below. Names
// are the ROS 1 node's (`grasp/enabled`); a ROS 2 file's nested maps and dotted names give the same names.
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "artvs/benchmark/sim_settings.h"

namespace artvs::node {

// The value of one parameter (a JSON scalar or array), or nullopt when it is not set.
using ParamLookup = std::function<std::optional<nlohmann::json>(const std::string& name)>;

// Typed parameters with defaults; Error naming the parameter when its type is wrong.
double param(const ParamLookup& lookup, const std::string& name, double fallback);
int param(const ParamLookup& lookup, const std::string& name, int fallback);
bool param(const ParamLookup& lookup, const std::string& name, bool fallback);
std::string param(const ParamLookup& lookup, const std::string& name, const std::string& fallback);
std::string param(const ParamLookup& lookup, const std::string& name, const char* fallback);
// A list of numbers; nullopt when absent, Error when not a list of numbers.
std::optional<std::vector<double>> numbers(const ParamLookup& lookup, const std::string& name);

// The preset keys (artvs sim --config, configs/*.yaml) a node was given: the YAML file named by `preset` first,
// then every parameter whose name is a preset key.
SimSettings settingsFromParams(const ParamLookup& lookup);

// `_name:=value` arguments (rosrun's private-parameter syntax): integers, numbers, true/false, [a, b] lists, text.
ParamLookup argumentParams(int argc, char** argv);
// A ROS 2 parameters file (`node_name: ros__parameters: {...}`, or `/**:` for every node); Error when the file
// cannot be read or has no section for `node_name`. `fallback` (e.g. arguments) is asked for names the file lacks.
ParamLookup yamlParams(const std::string& path, const std::string& node_name, ParamLookup fallback = {});
// A parameter map as JSON (the tests' and the Python side's way in).
ParamLookup jsonParams(nlohmann::json values);

}  // namespace artvs::node
