#include <gtest/gtest.h>

#include <random>

#include <Eigen/Dense>

#include "artvs/matching/geometric_filter.h"

using namespace artvs;

namespace {

Eigen::Vector2d apply(const Eigen::Matrix3d& h, const Eigen::Vector2d& p) {
  const Eigen::Vector3d q = h * p.homogeneous();
  return q.hnormalized();
}

}  // namespace

TEST(HomographyFilter, FlagsTheMatchesThatDisagreeWithTheDominantHomography) {
  Eigen::Matrix3d h;
  h << 0.9, -0.2, 60, 0.15, 1.05, -30, 1e-5, -2e-5, 1;  // a perspective view of a plane
  std::mt19937 gen(7);
  std::uniform_real_distribution<double> u(0, 1400), off(200, 600);
  Correspondences matches;
  std::vector<bool> truth;
  for (int i = 0; i < 80; ++i) {
    Correspondence c;
    c.current = Eigen::Vector2d(u(gen), u(gen) * 0.75);
    const bool outlier = i % 4 == 0;  // a quarter wrong, far off
    c.desired = apply(h, c.current) + (outlier ? Eigen::Vector2d(off(gen), -off(gen)) : Eigen::Vector2d(1, -1));
    matches.push_back(c);
    truth.push_back(!outlier);
  }
  const std::vector<bool> keep = homographyInliers(matches, 20.0);
  ASSERT_EQ(keep.size(), matches.size());
  for (size_t i = 0; i < keep.size(); ++i) EXPECT_EQ(keep[i], truth[i]) << i;
}

TEST(HomographyFilter, KeepsEverythingWhenItCannotJudge) {
  Correspondences few(7);
  for (int i = 0; i < 7; ++i)
    few[static_cast<size_t>(i)].current = few[static_cast<size_t>(i)].desired = Eigen::Vector2d(i * 10.0, i * i * 3.0);
  for (const bool k : homographyInliers(few, 5)) EXPECT_TRUE(k);
  EXPECT_TRUE(homographyInliers({}, 5).empty());
  Correspondences degenerate(12);  // every point the same: no homography
  for (const bool k : homographyInliers(degenerate, 5)) EXPECT_TRUE(k);
  EXPECT_STREQ(matchFilterName(MatchFilter::Homography), "homography");
  EXPECT_STREQ(matchFilterName(MatchFilter::None), "none");
}
