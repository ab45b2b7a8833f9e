#pragma once
// A dense grid of patch descriptors: what a backbone returns for one image (rows x cols patches, dim floats each,
// row-major, patch (r, c) at data[(r * cols + c) * dim]).
#include <cstddef>
#include <vector>

namespace artvs {

struct FeatureGrid {
  int rows = 0, cols = 0, dim = 0;
  std::vector<float> data;

  FeatureGrid() = default;
  FeatureGrid(int r, int c, int d) : rows(r), cols(c), dim(d), data(static_cast<std::size_t>(r) * c * d, 0.0f) {}
  int count() const { return rows * cols; }
  float* token(int r, int c) { return data.data() + (static_cast<std::size_t>(r) * cols + c) * dim; }
  const float* token(int r, int c) const { return data.data() + (static_cast<std::size_t>(r) * cols + c) * dim; }
  const float* token(int index) const { return data.data() + static_cast<std::size_t>(index) * dim; }
  bool empty() const { return data.empty(); }
};

}  // namespace artvs
