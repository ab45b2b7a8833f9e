#pragma once
// Order statistics for the benchmarks' per-frame figures, and the servo node's overhead table that the ROS 1 and
// ROS 2 benchmarks print alike (results/ros_overhead.txt, results/ros2_overhead.txt).
#include <algorithm>
#include <cstdio>
#include <vector>

#include <nlohmann/json.hpp>

namespace artvs::testing {

inline double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(p * static_cast<double>(v.size())))];
}

inline double median(std::vector<double> v) { return percentile(std::move(v), 0.5); }

// From the node's per-frame states (convert_ms, node_ms, method_ms, publish_ms_prev) and the measured latencies.
inline void printNodeOverhead(const std::vector<nlohmann::json>& states, const std::vector<double>& latency_ms,
                              double target_ms) {
  std::vector<double> convert, publish, method_ms, step, own;
  for (const auto& s : states) {
    convert.push_back(s["convert_ms"].get<double>());
    publish.push_back(s["publish_ms_prev"].get<double>());
    method_ms.push_back(s["method_ms"].get<double>());
    step.push_back(s["node_ms"].get<double>() - s["method_ms"].get<double>());
    own.push_back(step.back() + publish.back());
  }
  const double lat = median(latency_ms), meth = median(method_ms);
  const auto row = [](const char* what, const std::vector<double>& v) {
    std::printf("%-52s %8.3f %8.3f ms\n", what, median(v), percentile(v, 0.9));
  };
  std::printf("%-52s %8s %8s\n", "per frame", "median", "p90");
  row("conversion + frame checks", convert);
  row("node step without the method (conversion included)", step);
  row("publishing twist + state", publish);
  row("node's own overhead (step - method + publish)", own);
  row("method compute (reported separately)", method_ms);
  row("end-to-end: image stamp -> twist received", latency_ms);
  std::printf("%-52s %8.3f          ms\n", "end-to-end minus method (transport, sync, node)", lat - meth);
  std::printf("overhead / %.1f ms target: %.2f\n", target_ms, median(own) / target_ms);
}

}  // namespace artvs::testing
