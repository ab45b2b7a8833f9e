#include <gtest/gtest.h>

#include <set>

#include "artvs/core/random.h"

using namespace artvs;

TEST(NumpyRandom, MatchesNumpyRandomState42) {
  // numpy.random.RandomState(42).random_sample(3)
  NumpyRandom r(42);
  EXPECT_DOUBLE_EQ(r.randomSample(), 0.3745401188473625);
  EXPECT_DOUBLE_EQ(r.randomSample(), 0.9507143064099162);
  EXPECT_DOUBLE_EQ(r.randomSample(), 0.7319939418114051);
}

TEST(Rng, SameSeedSameStream) {
  Rng a = Rng::forStream(1, 5), b = Rng::forStream(1, 5), c = Rng::forStream(1, 6);
  const double x = a.uniform01();
  EXPECT_EQ(x, b.uniform01());
  EXPECT_NE(x, c.uniform01());
}

TEST(Rng, NormalMoments) {
  Rng r(3);
  double s = 0, s2 = 0;
  const int n = 200000;
  for (int i = 0; i < n; ++i) {
    const double x = r.normal();
    s += x;
    s2 += x * x;
  }
  EXPECT_NEAR(s / n, 0.0, 0.01);
  EXPECT_NEAR(s2 / n, 1.0, 0.01);
}

TEST(Rng, SampleWithoutReplacementIsDistinctAndClamped) {
  Rng r(9);
  const auto v = r.sampleWithoutReplacement(30, 24);
  EXPECT_EQ(v.size(), 24u);
  EXPECT_EQ(std::set<int>(v.begin(), v.end()).size(), 24u);
  EXPECT_EQ(r.sampleWithoutReplacement(5, 24).size(), 5u);
  EXPECT_TRUE(r.sampleWithoutReplacement(0, 3).empty());
}
