#pragma once
// Random feature grids for matching and descriptor tests (standard normal tokens from a seeded stream).
#include <cstdint>

#include "artvs/core/feature_grid.h"
#include "artvs/core/random.h"

namespace artvs::test {

inline FeatureGrid randomGrid(int rows, int cols, int dim, uint64_t seed) {
  Rng rng(seed);
  FeatureGrid g(rows, cols, dim);
  for (float& v : g.data) v = static_cast<float>(rng.normal());
  return g;
}

}  // namespace artvs::test
