#pragma once
// Order statistics for the benchmarks' per-frame figures.
#include <algorithm>
#include <vector>

namespace artvs::testing {

inline double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(p * static_cast<double>(v.size())))];
}

inline double median(std::vector<double> v) { return percentile(std::move(v), 0.5); }

}  // namespace artvs::testing
