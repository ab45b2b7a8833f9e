#include "artvs/features/dense_descriptors.h"

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "artvs/core/error.h"

namespace artvs {
namespace {

using RowMajorMatrix = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// A grid's tokens viewed as an N x D row-major matrix, without copying.
Eigen::Map<const RowMajorMatrix> tokens(const FeatureGrid& g) { return {g.data.data(), g.count(), g.dim}; }

void checkGrid(const FeatureGrid& g, const char* what) {
  if (g.rows <= 0 || g.cols <= 0 || g.dim <= 0 || g.data.size() != static_cast<size_t>(g.count()) * g.dim)
    throw Error(std::string("dense descriptors: malformed ") + what + " feature grid");
}

int clampIndex(int v, int n) { return std::clamp(v, 0, n - 1); }

// Similarity matrices at least this large (entries) are filled by several threads; smaller ones (a 256 x 256
// tile: 65536) stay on the calling thread, where the tiles themselves may be shared out.
constexpr int64_t kParallelEntries = int64_t{1} << 20;

// Norms below this are treated as zero vectors (their cosine with anything is 0).
constexpr float kTinyNorm = 1e-12f;

float safeInverse(float norm) { return norm > kTinyNorm ? 1.0f / norm : 0.0f; }

// Binned norms: sqrt of the sum of the 9 edge-clamped squared token norms (METHOD.md section 2).
Eigen::VectorXf binnedNorms(const FeatureGrid& g) {
  const Eigen::VectorXf sq = tokens(g).rowwise().squaredNorm();
  Eigen::VectorXf out(g.count());
  for (int y = 0; y < g.rows; ++y)
    for (int x = 0; x < g.cols; ++x) {
      float s = 0;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) s += sq(clampIndex(y + dy, g.rows) * g.cols + clampIndex(x + dx, g.cols));
      out(y * g.cols + x) = std::sqrt(s);
    }
  return out;
}

}  // namespace

FeatureGrid binDescriptorsNaive(const FeatureGrid& grid) {
  checkGrid(grid, "input");
  const int d = grid.dim;
  FeatureGrid out(grid.rows, grid.cols, 9 * d);
  for (int y = 0; y < grid.rows; ++y)
    for (int x = 0; x < grid.cols; ++x) {
      float* dst = out.token(y, x);
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const float* src = grid.token(clampIndex(y + dy, grid.rows), clampIndex(x + dx, grid.cols));
          std::copy(src, src + d, dst + ((dy + 1) * 3 + (dx + 1)) * d);
        }
    }
  return normalizeDescriptors(out);
}

FeatureGrid normalizeDescriptors(const FeatureGrid& grid) {
  checkGrid(grid, "input");
  FeatureGrid out = grid;
  Eigen::Map<RowMajorMatrix> m(out.data.data(), out.count(), out.dim);
  for (int i = 0; i < m.rows(); ++i) m.row(i) *= safeInverse(m.row(i).norm());
  return out;
}

void tokenDotProducts(const FeatureGrid& desired, const FeatureGrid& current, Eigen::MatrixXf& out) {
  checkGrid(desired, "desired");
  checkGrid(current, "current");
  if (desired.dim != current.dim) throw Error("dense descriptors: desired and current token widths differ");
  out.resize(desired.count(), current.count());  // keeps the storage when the size is unchanged
  out.noalias() = tokens(desired) * tokens(current).transpose();
}

Eigen::MatrixXf tokenDotProducts(const FeatureGrid& desired, const FeatureGrid& current) {
  Eigen::MatrixXf out;
  tokenDotProducts(desired, current, out);
  return out;
}

void binnedCosineSimilarity(const FeatureGrid& desired, const FeatureGrid& current, Eigen::MatrixXf& out,
                            Eigen::MatrixXf& products) {
  // The token products are the caller's scratch (SimilarityWorkspace): at full resolution (6030 x 6030, 145 MB) a
  // fresh matrix every iteration costs more in page faults than the shifted sums below.
  Eigen::MatrixXf& s = products;
  tokenDotProducts(desired, current, s);
  const int nd = desired.count(), cc = current.cols, cr = current.rows;
  out.resize(nd, current.count());
  out.setZero();

  // Column-major: column j of the output (current patch (yj, xj)) gathers, for each offset o = (dy, dx), the column
  // of S at the clamped current neighbour, read at the clamped desired neighbours. Within one desired grid row the
  // clamped neighbours are a contiguous run shifted by dx except at the two ends, so each add is a vector op.
  // Output columns are independent: shared over the threads for large grids (each sum keeps its order).
  const int dr = desired.rows, dc = desired.cols;
#pragma omp parallel for schedule(static) if (static_cast <int64_t>(nd) * current.count() >= kParallelEntries)
  for (int yj = 0; yj < cr; ++yj)
    for (int xj = 0; xj < cc; ++xj) {
      auto dst = out.col(yj * cc + xj);
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const auto src = s.col(clampIndex(yj + dy, cr) * cc + clampIndex(xj + dx, cc));
          for (int yi = 0; yi < dr; ++yi) {
            const int row = clampIndex(yi + dy, dr) * dc;  // start of the clamped desired neighbour row
            const int base = yi * dc;
            if (dc == 1) {
              dst(base) += src(row);
            } else if (dx == 0) {
              dst.segment(base, dc) += src.segment(row, dc);
            } else if (dx < 0) {  // x - 1, clamped: [0, 0, 1, ..., dc - 2]
              dst(base) += src(row);
              dst.segment(base + 1, dc - 1) += src.segment(row, dc - 1);
            } else {  // x + 1, clamped: [1, 2, ..., dc - 1, dc - 1]
              dst.segment(base, dc - 1) += src.segment(row + 1, dc - 1);
              dst(base + dc - 1) += src(row + dc - 1);
            }
          }
        }
    }

  const Eigen::VectorXf inv_d = binnedNorms(desired).unaryExpr(&safeInverse);
  const Eigen::VectorXf inv_c = binnedNorms(current).unaryExpr(&safeInverse);
  out.array().colwise() *= inv_d.array();
  out.array().rowwise() *= inv_c.transpose().array();
}

Eigen::MatrixXf binnedCosineSimilarity(const FeatureGrid& desired, const FeatureGrid& current) {
  Eigen::MatrixXf out, products;
  binnedCosineSimilarity(desired, current, out, products);
  return out;
}

void cosineSimilarity(const FeatureGrid& desired, const FeatureGrid& current, Eigen::MatrixXf& out) {
  tokenDotProducts(desired, current, out);
  const Eigen::VectorXf inv_d = tokens(desired).rowwise().norm().unaryExpr(&safeInverse);
  const Eigen::VectorXf inv_c = tokens(current).rowwise().norm().unaryExpr(&safeInverse);
  out.array().colwise() *= inv_d.array();
  out.array().rowwise() *= inv_c.transpose().array();
}

Eigen::MatrixXf cosineSimilarity(const FeatureGrid& desired, const FeatureGrid& current) {
  Eigen::MatrixXf out;
  cosineSimilarity(desired, current, out);
  return out;
}

void patchSimilarity(const FeatureGrid& desired, const FeatureGrid& current, Binning binning,
                     SimilarityWorkspace& workspace) {
  if (binning == Binning::LogHierarchy1)
    binnedCosineSimilarity(desired, current, workspace.similarity, workspace.products);
  else cosineSimilarity(desired, current, workspace.similarity);
}

Eigen::MatrixXf patchSimilarity(const FeatureGrid& desired, const FeatureGrid& current, Binning binning) {
  SimilarityWorkspace workspace;
  patchSimilarity(desired, current, binning, workspace);
  return std::move(workspace.similarity);
}

}  // namespace artvs
