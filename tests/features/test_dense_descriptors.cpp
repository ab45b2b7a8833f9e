#include <gtest/gtest.h>

#include <cmath>

#include "artvs/core/random.h"
#include "artvs/features/dense_descriptors.h"
#include "common/random_grid.h"

using namespace artvs;

namespace {

using test::randomGrid;

// Dot products of two descriptor grids, written out element by element (no Eigen) as the reference.
Eigen::MatrixXf naiveDots(const FeatureGrid& a, const FeatureGrid& b) {
  Eigen::MatrixXf m(a.count(), b.count());
  for (int i = 0; i < a.count(); ++i)
    for (int j = 0; j < b.count(); ++j) {
      double s = 0;
      for (int k = 0; k < a.dim; ++k) s += static_cast<double>(a.token(i)[k]) * b.token(j)[k];
      m(i, j) = static_cast<float>(s);
    }
  return m;
}

}  // namespace

TEST(BinDescriptorsNaive, ConcatenatesClampedNeighbourhoodRowMajor) {
  // Token of patch (r, c) = [r, c]: the binned descriptor (before normalisation) must list the clamped neighbours.
  FeatureGrid g(3, 4, 2);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) {
      g.token(r, c)[0] = static_cast<float>(r + 1);
      g.token(r, c)[1] = static_cast<float>(c + 1);
    }
  const FeatureGrid b = binDescriptorsNaive(g);
  ASSERT_EQ(b.dim, 18);
  ASSERT_EQ(b.rows, 3);
  ASSERT_EQ(b.cols, 4);
  // Corner (0, 0): neighbours clamp to rows {0,0,1} and cols {0,0,1}.
  const float expected[18] = {1, 1, 1, 1, 1, 2, 1, 1, 1, 1, 1, 2, 2, 1, 2, 1, 2, 2};
  float norm = 0;
  for (float v : expected) norm += v * v;
  norm = std::sqrt(norm);
  for (int k = 0; k < 18; ++k) EXPECT_NEAR(b.token(0, 0)[k], expected[k] / norm, 1e-6f) << k;
  // Right edge (1, 3): cols {2, 3, 3}, rows {0, 1, 2}; entry 5 is (row 1, col 3 clamped from 4) = [2, 4].
  float n2 = 0;
  for (int k = 0; k < 18; ++k) n2 += b.token(1, 3)[k] * b.token(1, 3)[k];
  EXPECT_NEAR(n2, 1.0f, 1e-6f);
  const float ratio = b.token(1, 3)[10] / b.token(1, 3)[11];  // offset (0, +1): token (1, 3) = [2, 4]
  EXPECT_NEAR(ratio, 0.5f, 1e-6f);
  EXPECT_NEAR(b.token(1, 3)[0] / b.token(1, 3)[1], 1.0f / 3.0f, 1e-6f);  // offset (-1, -1): token (0, 2) = [1, 3]
}

TEST(BinnedCosineSimilarity, EqualsNaiveConcatenationOnNonSquareGrids) {
  const FeatureGrid d = randomGrid(5, 7, 6, 1), c = randomGrid(4, 9, 6, 2);
  const Eigen::MatrixXf fast = binnedCosineSimilarity(d, c);
  const Eigen::MatrixXf ref = naiveDots(binDescriptorsNaive(d), binDescriptorsNaive(c));
  ASSERT_EQ(fast.rows(), d.count());
  ASSERT_EQ(fast.cols(), c.count());
  EXPECT_LT((fast - ref).cwiseAbs().maxCoeff(), 1e-5f);
}

TEST(BinnedCosineSimilarity, EqualsNaiveOnDegenerateGrids) {
  // Single row, single column and 1 x 1 grids exercise every clamping branch.
  const FeatureGrid shapes[][2] = {{randomGrid(1, 6, 3, 3), randomGrid(1, 5, 3, 4)},
                                   {randomGrid(6, 1, 3, 5), randomGrid(2, 1, 3, 6)},
                                   {randomGrid(1, 1, 3, 7), randomGrid(3, 2, 3, 8)},
                                   {randomGrid(2, 2, 4, 9), randomGrid(2, 2, 4, 10)}};
  for (const auto& p : shapes) {
    const Eigen::MatrixXf fast = binnedCosineSimilarity(p[0], p[1]);
    const Eigen::MatrixXf ref = naiveDots(binDescriptorsNaive(p[0]), binDescriptorsNaive(p[1]));
    EXPECT_LT((fast - ref).cwiseAbs().maxCoeff(), 1e-5f) << p[0].rows << "x" << p[0].cols;
  }
}

TEST(BinnedCosineSimilarity, EqualsNaiveOnSquareGridOfRealisticSize) {
  const FeatureGrid d = randomGrid(16, 16, 32, 11), c = randomGrid(16, 16, 32, 12);
  const Eigen::MatrixXf ref = naiveDots(binDescriptorsNaive(d), binDescriptorsNaive(c));
  EXPECT_LT((binnedCosineSimilarity(d, c) - ref).cwiseAbs().maxCoeff(), 1e-5f);
}

TEST(BinnedCosineSimilarity, ZeroTokensGiveZeroNotNaN) {
  FeatureGrid d(2, 2, 3), c = randomGrid(2, 2, 3, 13);
  const Eigen::MatrixXf s = binnedCosineSimilarity(d, c);
  EXPECT_TRUE(s.allFinite());
  EXPECT_EQ(s.cwiseAbs().maxCoeff(), 0.0f);
}

TEST(CosineSimilarity, IsPlainCosineOfRawTokens) {
  const FeatureGrid d = randomGrid(3, 4, 5, 14), c = randomGrid(2, 3, 5, 15);
  const Eigen::MatrixXf ref = naiveDots(normalizeDescriptors(d), normalizeDescriptors(c));
  EXPECT_LT((cosineSimilarity(d, c) - ref).cwiseAbs().maxCoeff(), 1e-5f);
  EXPECT_LT((patchSimilarity(d, c, Binning::None) - ref).cwiseAbs().maxCoeff(), 1e-5f);
  // Binning changes the answer on random data, so the switch is real.
  EXPECT_GT((patchSimilarity(d, c, Binning::LogHierarchy1) - ref).cwiseAbs().maxCoeff(), 1e-2f);
}

TEST(BinnedCosineSimilarity, RejectsMismatchedWidths) {
  EXPECT_ANY_THROW(binnedCosineSimilarity(randomGrid(2, 2, 3, 1), randomGrid(2, 2, 4, 2)));
}
