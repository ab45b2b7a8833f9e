#include "artvs/node/node_params.h"

#include <cstdlib>
#include <map>

#include <yaml-cpp/yaml.h>

#include "artvs/core/error.h"

namespace artvs::node {

namespace {

std::optional<nlohmann::json> find(const ParamLookup& lookup, const std::string& name) {
  if (!lookup) return std::nullopt;
  return lookup(name);
}

// One `_name:=value` text as the JSON value a typed parameter reads.
nlohmann::json scalarFromText(const std::string& text) {
  char* end = nullptr;
  const long as_int = std::strtol(text.c_str(), &end, 10);
  if (!text.empty() && *end == '\0') return static_cast<int>(as_int);
  const double as_double = std::strtod(text.c_str(), &end);
  if (!text.empty() && *end == '\0') return as_double;
  if (text == "true" || text == "false") return text == "true";
  return text;
}

nlohmann::json fromYaml(const YAML::Node& n, const std::string& where) {
  if (n.IsSequence()) {
    nlohmann::json a = nlohmann::json::array();
    for (const auto& e : n) a.push_back(fromYaml(e, where));
    return a;
  }
  if (!n.IsScalar()) throw Error("parameter " + where + " must be a scalar or a list");
  // An unquoted YAML scalar is typed by its text, as ROS 2's parameter loader does; a quoted one stays text.
  if (n.Tag() == "!") return n.as<std::string>();
  return scalarFromText(n.as<std::string>());
}

// Nested maps become `a/b` names; a ROS 2 dotted name `a.b` is the same parameter.
void flatten(const YAML::Node& n, const std::string& prefix, std::map<std::string, nlohmann::json>& out) {
  for (const auto& kv : n) {
    std::string key = kv.first.as<std::string>();
    for (char& c : key)
      if (c == '.') c = '/';
    const std::string name = prefix.empty() ? key : prefix + "/" + key;
    if (kv.second.IsMap()) flatten(kv.second, name, out);
    else out[name] = fromYaml(kv.second, name);
  }
}

}  // namespace

double param(const ParamLookup& lookup, const std::string& name, double fallback) {
  const auto v = find(lookup, name);
  if (!v) return fallback;
  if (!v->is_number()) throw Error("parameter ~" + name + " must be a number");
  return v->get<double>();
}

int param(const ParamLookup& lookup, const std::string& name, int fallback) {
  const auto v = find(lookup, name);
  if (!v) return fallback;
  if (!v->is_number_integer()) throw Error("parameter ~" + name + " must be an integer");
  return v->get<int>();
}

bool param(const ParamLookup& lookup, const std::string& name, bool fallback) {
  const auto v = find(lookup, name);
  if (!v) return fallback;
  if (!v->is_boolean()) throw Error("parameter ~" + name + " must be true or false");
  return v->get<bool>();
}

std::string param(const ParamLookup& lookup, const std::string& name, const std::string& fallback) {
  const auto v = find(lookup, name);
  if (!v) return fallback;
  if (!v->is_string()) throw Error("parameter ~" + name + " must be a string");
  return v->get<std::string>();
}

std::string param(const ParamLookup& lookup, const std::string& name, const char* fallback) {
  return param(lookup, name, std::string(fallback));
}

std::optional<std::vector<double>> numbers(const ParamLookup& lookup, const std::string& name) {
  const auto v = find(lookup, name);
  if (!v) return std::nullopt;
  std::vector<double> out;
  if (v->is_array())
    for (const auto& e : *v)
      if (e.is_number()) out.push_back(e.get<double>());
  if (!v->is_array() || out.size() != v->size()) throw Error("parameter ~" + name + " must be a list of numbers");
  return out;
}

SimSettings settingsFromParams(const ParamLookup& lookup) {
  SimSettings settings;
  const std::string preset = param(lookup, "preset", std::string());
  if (!preset.empty()) settings = loadSimSettingsYaml(preset);
  for (const auto& [key, description] : simSettingKeys()) {
    const auto v = find(lookup, key);
    if (!v) continue;
    if (v->is_string()) settings[key] = v->get<std::string>();
    else if (v->is_boolean()) settings[key] = v->get<bool>() ? "true" : "false";
    else if (v->is_number_integer()) settings[key] = std::to_string(v->get<long>());
    else if (v->is_number()) settings[key] = std::to_string(v->get<double>());
    else throw Error("parameter ~" + key + " must be a scalar (" + description + ")");
  }
  return settings;
}

ParamLookup argumentParams(int argc, char** argv) {
  std::map<std::string, nlohmann::json> values;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const size_t eq = a.find(":=");
    if (a.size() < 2 || a[0] != '_' || eq == std::string::npos) continue;
    const std::string text = a.substr(eq + 2);
    nlohmann::json v;
    if (text.size() >= 2 && text.front() == '[' && text.back() == ']') {
      v = nlohmann::json::array();
      size_t start = 1;
      while (start < text.size() - 1) {
        const size_t comma = std::min(text.find(',', start), text.size() - 1);
        std::string item = text.substr(start, comma - start);
        item.erase(0, item.find_first_not_of(' '));
        item.erase(item.find_last_not_of(' ') + 1);
        if (!item.empty()) v.push_back(scalarFromText(item));
        start = comma + 1;
      }
    } else {
      v = scalarFromText(text);
    }
    values[a.substr(1, eq - 1)] = v;
  }
  return [values](const std::string& name) -> std::optional<nlohmann::json> {
    const auto it = values.find(name);
    if (it == values.end()) return std::nullopt;
    return it->second;
  };
}

ParamLookup yamlParams(const std::string& path, const std::string& node_name, ParamLookup fallback) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::Exception& e) {
    throw Error("cannot read the parameters file '" + path + "': " + e.what());
  }
  if (!root.IsMap()) throw Error("parameters file '" + path + "' is not a map of node names");
  std::map<std::string, nlohmann::json> values;
  bool found = false;
  // `/**` applies to every node; the node's own section (with or without a leading slash) overrides it.
  for (const std::string& section : {std::string("/**"), node_name, "/" + node_name}) {
    const YAML::Node s = root[section];
    if (!s) continue;
    const YAML::Node p = s["ros__parameters"];
    if (!p || !p.IsMap()) throw Error("parameters file '" + path + "': " + section + " has no ros__parameters map");
    try {
      flatten(p, "", values);
    } catch (const YAML::Exception& e) {
      throw Error("parameters file '" + path + "': " + e.what());
    }
    found = true;
  }
  if (!found) throw Error("parameters file '" + path + "' has no section '" + node_name + ": ros__parameters:'");
  return [values, fallback](const std::string& name) -> std::optional<nlohmann::json> {
    const auto it = values.find(name);
    if (it != values.end()) return it->second;
    return fallback ? fallback(name) : std::nullopt;
  };
}

ParamLookup jsonParams(nlohmann::json values) {
  return [values](const std::string& name) -> std::optional<nlohmann::json> {
    const auto it = values.find(name);
    if (it == values.end()) return std::nullopt;
    return *it;
  };
}

}  // namespace artvs::node
