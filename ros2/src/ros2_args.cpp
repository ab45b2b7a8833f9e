#include "ros2_args.h"

#include <vector>

#include "artvs/core/error.h"

namespace artvs::ros2 {

RosArgs parseRosArgs(int argc, char** argv, const std::string& default_node_name) {
  RosArgs a;
  a.node_name = default_node_name;
  std::vector<std::string> files;
  std::vector<char*> plain = {argv[0]};  // `-p name:=value` becomes `_name:=value` for argumentParams
  std::vector<std::string> storage;
  storage.reserve(static_cast<size_t>(argc));
  bool ros_args = false;
  for (int i = 1; i < argc; ++i) {
    const std::string s = argv[i];
    if (s == "--ros-args") {
      ros_args = true;
      continue;
    }
    if (s == "--") {
      ros_args = false;
      continue;
    }
    const auto next = [&](const char* what) {
      if (i + 1 >= argc) throw Error(std::string(what) + " needs a value");
      return std::string(argv[++i]);
    };
    if (ros_args && s == "--params-file") {
      files.push_back(next("--params-file"));
    } else if (ros_args && (s == "-p" || s == "--param")) {
      std::string name_value = next("-p");
      name_value.insert(name_value.begin(), '_');
      storage.push_back(std::move(name_value));
      plain.push_back(storage.back().data());
    } else if (ros_args && (s == "-r" || s == "--remap")) {
      const std::string r = next("-r");
      const size_t eq = r.find(":=");
      if (eq == std::string::npos || eq == 0) throw Error("remap '" + r + "' is not from:=to");
      const std::string from = r.substr(0, eq), to = r.substr(eq + 2);
      if (from == "__node" || from == "__name") a.node_name = to;
      else if (from == "__ns") {
        a.ns = to;
        if (a.ns.empty() || a.ns[0] != '/') a.ns.insert(a.ns.begin(), '/');
      } else a.remaps[from] = to;
    } else if (s.size() > 1 && s[0] == '_' && s.find(":=") != std::string::npos) {
      plain.push_back(argv[i]);
    }
  }
  node::ParamLookup lookup = node::argumentParams(static_cast<int>(plain.size()), plain.data());
  // Later files override earlier ones; `-p` overrides every file, as in ROS 2.
  node::ParamLookup from_files;
  for (const std::string& f : files) from_files = node::yamlParams(f, a.node_name, from_files);
  a.params = [lookup, from_files](const std::string& name) -> std::optional<nlohmann::json> {
    if (auto v = lookup(name)) return v;
    return from_files ? from_files(name) : std::nullopt;
  };
  return a;
}

}  // namespace artvs::ros2
