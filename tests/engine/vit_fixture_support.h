#pragma once
// Shared helpers for the golden-fixture tests (../shared/fixtures/vit, BACKBONES.md "Golden fixtures").
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "artvs/backbone/backbone.h"
#include "artvs/core/feature_grid.h"
#include "artvs/core/npy.h"

namespace artvs::test {

struct FixtureCase {
  std::string name;
  int height = 0, width = 0;
};

struct FixtureFolder {
  std::vector<FixtureCase> cases;
  BackboneOptions options;  // pos_interp as the fixture was produced
};

inline FixtureFolder readFixtureFolder(const std::filesystem::path& dir) {
  std::ifstream in(dir / "cases.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  FixtureFolder f;
  for (const auto& c : j["cases"])
    f.cases.push_back({c["case"].get<std::string>(), c["height"].get<int>(), c["width"].get<int>()});
  if (j.contains("pos_embed_interpolation"))
    f.options.pos_interp = j["pos_embed_interpolation"] == "official" ? PosInterp::Official : PosInterp::Hf;
  return f;
}

inline float maxAbsDifference(const std::vector<float>& a, const std::vector<float>& b) {
  float m = 0;
  for (size_t i = 0; i < std::min(a.size(), b.size()); ++i) m = std::max(m, std::abs(a[i] - b[i]));
  return m;
}

// Mean over tokens of the cosine similarity between corresponding tokens of two grids.
inline double meanTokenCosine(const FeatureGrid& a, const FeatureGrid& b) {
  double total = 0;
  for (int i = 0; i < a.count(); ++i) {
    const float* x = a.token(i);
    const float* y = b.token(i);
    double xy = 0, xx = 0, yy = 0;
    for (int d = 0; d < a.dim; ++d) {
      xy += double(x[d]) * y[d];
      xx += double(x[d]) * x[d];
      yy += double(y[d]) * y[d];
    }
    total += xy / std::sqrt(xx * yy + 1e-30);
  }
  return total / a.count();
}

}  // namespace artvs::test
