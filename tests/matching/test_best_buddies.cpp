#include <gtest/gtest.h>
#include <omp.h>

#include <set>
#include <utility>
#include <vector>

#include <opencv2/features2d.hpp>

#include "artvs/core/error.h"
#include "artvs/core/random.h"
#include "artvs/features/dense_descriptors.h"
#include "artvs/matching/best_buddies.h"
#include "common/random_grid.h"

using namespace artvs;

namespace {

using test::randomGrid;

cv::Mat asMat(const FeatureGrid& g) {
  return cv::Mat(g.count(), g.dim, CV_32F, const_cast<float*>(g.data.data())).clone();
}

// OpenCV's brute-force cross-checked matches on the L2-normalised binned descriptors: (desired, current) pairs.
std::set<std::pair<int, int>> crossCheckedPairs(const FeatureGrid& d, const FeatureGrid& c) {
  cv::BFMatcher matcher(cv::NORM_L2, true);
  std::vector<cv::DMatch> m;
  matcher.match(asMat(binDescriptorsNaive(d)), asMat(binDescriptorsNaive(c)), m);
  std::set<std::pair<int, int>> out;
  for (const auto& x : m) out.insert({x.queryIdx, x.trainIdx});
  return out;
}

}  // namespace

TEST(BestBuddies, EqualsOpenCvCrossCheckOnRandomGrids) {
  // For unit vectors the L2 nearest neighbour is the highest-cosine one, so the two must agree exactly.
  for (uint64_t seed = 1; seed <= 4; ++seed) {
    const FeatureGrid d = randomGrid(9, 11, 8, seed), c = randomGrid(10, 8, 8, 100 + seed);
    std::set<std::pair<int, int>> ours;
    for (const PatchMatch& m : bestBuddies(binnedCosineSimilarity(d, c))) ours.insert({m.desired, m.current});
    const auto ref = crossCheckedPairs(d, c);
    EXPECT_FALSE(ref.empty());
    EXPECT_EQ(ours, ref) << "seed " << seed;
  }
}

TEST(BestBuddies, EqualsOpenCvCrossCheckOnShiftedCopy) {
  // The current grid is the desired one shifted by two columns plus noise: many true buddies, ties-free.
  const FeatureGrid d = randomGrid(12, 12, 16, 7);
  FeatureGrid c = randomGrid(12, 12, 16, 8);
  for (int r = 0; r < 12; ++r)
    for (int x = 0; x + 2 < 12; ++x)
      for (int k = 0; k < 16; ++k) c.token(r, x + 2)[k] = d.token(r, x)[k] + 0.1f * c.token(r, x + 2)[k];
  const PatchMatches bb = bestBuddies(binnedCosineSimilarity(d, c));
  std::set<std::pair<int, int>> ours;
  for (const PatchMatch& m : bb) ours.insert({m.desired, m.current});
  EXPECT_EQ(ours, crossCheckedPairs(d, c));
  EXPECT_GT(bb.size(), 60u);
}

TEST(BestBuddies, KeepsOnlyMutualPairsWithTheirCosine) {
  Eigen::MatrixXf s(3, 3);
  s << 0.9f, 0.1f, 0.0f,  // 0 -> 0, and 0 is column 0's best: buddy
      0.8f, 0.2f, 0.3f,   // 1 -> 0, but column 0 prefers 0: not a buddy
      0.0f, 0.7f, 0.6f;   // 2 -> 1, column 1's best is 2: buddy
  const PatchMatches bb = bestBuddies(s);
  ASSERT_EQ(bb.size(), 2u);
  EXPECT_EQ(bb[0].desired, 0);
  EXPECT_EQ(bb[0].current, 0);
  EXPECT_FLOAT_EQ(bb[0].cosine, 0.9f);
  EXPECT_EQ(bb[1].desired, 2);
  EXPECT_EQ(bb[1].current, 1);
  EXPECT_FLOAT_EQ(bb[1].cosine, 0.7f);
}

TEST(SampleMatches, DrawsDistinctPairsReproducibly) {
  PatchMatches all;
  for (int i = 0; i < 50; ++i) all.push_back({i, 49 - i, static_cast<float>(i) / 50});
  Rng a(5), b(5), c(6);
  const PatchMatches s = sampleMatches(all, 24, a);
  ASSERT_EQ(s.size(), 24u);
  std::set<int> seen;
  for (const auto& m : s) {
    EXPECT_EQ(m.current, 49 - m.desired);  // pairs stay intact
    seen.insert(m.desired);
  }
  EXPECT_EQ(seen.size(), 24u);
  const PatchMatches s2 = sampleMatches(all, 24, b), s3 = sampleMatches(all, 24, c);
  for (size_t i = 0; i < s.size(); ++i) EXPECT_EQ(s[i].desired, s2[i].desired);
  bool differs = false;
  for (size_t i = 0; i < s.size(); ++i) differs |= s[i].desired != s3[i].desired;
  EXPECT_TRUE(differs);
  EXPECT_EQ(sampleMatches(all, 80, a).size(), 50u);
}

TEST(PatchGeometry, MapsPatchCentresToOriginalPixels) {
  // A 16 x 16 grid (patch 16) fed at 256 x 256 from a 1440 x 1080 image: u = (c + 0.5) 16 * 1440 / 256.
  const PatchGeometry g = PatchGeometry::forInput(16, 16, 256, 256, 1440, 1080);
  const Eigen::Vector2d p = g.pixel(3 * 16 + 5);
  EXPECT_DOUBLE_EQ(p.x(), 5.5 * 16 * 1440.0 / 256.0);
  EXPECT_DOUBLE_EQ(p.y(), 3.5 * 16 * 1080.0 / 256.0);
  const Correspondences c = toCorrespondences({{0, 255, 0.5f}}, g, g);
  ASSERT_EQ(c.size(), 1u);
  EXPECT_DOUBLE_EQ(c[0].desired.x(), 8 * 1440.0 / 256.0);
  EXPECT_DOUBLE_EQ(c[0].current.y(), 15.5 * 16 * 1080.0 / 256.0);
  EXPECT_DOUBLE_EQ(c[0].score, 0.5);
  EXPECT_EQ(c[0].tile, -1);
}

namespace {

// Plain double loop: first maximum (lowest index) per row and per column, pairs that choose each other.
std::vector<std::pair<int, int>> naiveBuddies(const Eigen::MatrixXf& s) {
  std::vector<int> row_arg(static_cast<size_t>(s.rows())), col_arg(static_cast<size_t>(s.cols()));
  for (int i = 0; i < s.rows(); ++i)
    for (int j = 1; j < s.cols(); ++j)
      if (s(i, j) > s(i, row_arg[static_cast<size_t>(i)])) row_arg[static_cast<size_t>(i)] = j;
  for (int j = 0; j < s.cols(); ++j)
    for (int i = 1; i < s.rows(); ++i)
      if (s(i, j) > s(col_arg[static_cast<size_t>(j)], j)) col_arg[static_cast<size_t>(j)] = i;
  std::vector<std::pair<int, int>> out;
  for (int i = 0; i < s.rows(); ++i)
    if (col_arg[static_cast<size_t>(row_arg[static_cast<size_t>(i)])] == i)
      out.push_back({i, row_arg[static_cast<size_t>(i)]});
  return out;
}

std::vector<std::pair<int, int>> pairsOf(const PatchMatches& m) {
  std::vector<std::pair<int, int>> out;
  for (const PatchMatch& x : m) out.push_back({x.desired, x.current});
  return out;
}

}  // namespace

TEST(BestBuddies, LargeMatricesSplitOverThreadsGiveTheOnePassResult) {
  // 1200 x 1100 entries of only four values: ties everywhere, also across the column ranges of the threads. The
  // lowest index must win every tie, as in one pass.
  Rng rng(5);
  Eigen::MatrixXf s(1200, 1100);
  for (Eigen::Index j = 0; j < s.cols(); ++j)
    for (Eigen::Index i = 0; i < s.rows(); ++i) s(i, j) = static_cast<float>(rng.below(4));
  for (const int threads : {1, 2, 3}) {
    omp_set_num_threads(threads);
    EXPECT_EQ(pairsOf(bestBuddies(s)), naiveBuddies(s)) << threads << " threads";
  }
  omp_set_num_threads(omp_get_num_procs());
}

TEST(BestBuddies, FullSizeSimilarityIsTheSameOnOneOrSeveralThreads) {
  // 40 x 40 patch grids: 2.56 M similarities, above the size where the shifted sums are shared over the threads.
  // Every entry must be bit-identical (each sum keeps its order), and the buddies equal OpenCV's cross-check.
  const FeatureGrid d = randomGrid(40, 40, 8, 21), c = randomGrid(40, 40, 8, 22);
  omp_set_num_threads(1);
  const Eigen::MatrixXf one = binnedCosineSimilarity(d, c);
  omp_set_num_threads(2);
  Eigen::MatrixXf two;
  Eigen::MatrixXf products;
  binnedCosineSimilarity(d, c, two, products);
  binnedCosineSimilarity(d, c, two, products);  // reused storage
  omp_set_num_threads(omp_get_num_procs());
  ASSERT_EQ(one.rows(), two.rows());
  EXPECT_TRUE((one.array() == two.array()).all());
  std::set<std::pair<int, int>> ours;
  for (const PatchMatch& m : bestBuddies(two)) ours.insert({m.desired, m.current});
  EXPECT_EQ(ours, crossCheckedPairs(d, c));
}

TEST(BestBuddies, SuppressedDesiredPatchesNeitherMatchNorBlock) {
  // Desired 0 and 1 both prefer current 0; desired 0 wins it. With desired 0 suppressed (background of the target
  // mask), desired 1 gets current 0 instead; an empty mask keeps everything; a wrong-sized mask is an Error.
  Eigen::MatrixXf sim(3, 2);
  sim << 0.9f, 0.1f,  //
      0.8f, 0.2f,     //
      0.1f, 0.7f;
  Eigen::MatrixXf all = sim;
  const PatchMatches plain = bestBuddies(all, {});
  ASSERT_EQ(plain.size(), 2u);
  EXPECT_EQ(plain[0].desired, 0);
  EXPECT_EQ(plain[0].current, 0);
  Eigen::MatrixXf masked = sim;
  const PatchMatches m = bestBuddies(masked, std::vector<bool>{false, true, true});
  ASSERT_EQ(m.size(), 2u);
  EXPECT_EQ(m[0].desired, 1);
  EXPECT_EQ(m[0].current, 0);
  EXPECT_FLOAT_EQ(m[0].cosine, 0.8f);
  EXPECT_EQ(m[1].desired, 2);
  Eigen::MatrixXf none = sim;
  EXPECT_TRUE(bestBuddies(none, std::vector<bool>{false, false, false}).empty());
  Eigen::MatrixXf wrong = sim;
  EXPECT_THROW(bestBuddies(wrong, std::vector<bool>{true}), Error);
}
