#include <gtest/gtest.h>

#include <cstdlib>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "artvs/core/error.h"
#include "artvs/features/classical_matcher.h"

using namespace artvs;

namespace {

cv::Mat defaultPhoto() {
  const cv::Mat img =
      cv::imread("/usr/share/visp-images-data/ViSP-images/Solvay/Solvay_conference_1927_Version2_1280x881.png");
  return img;
}

}  // namespace

class ClassicalMatcherTest : public ::testing::TestWithParam<ClassicalKind> {};

TEST_P(ClassicalMatcherTest, CorrespondencesFollowAKnownHomography) {
  const cv::Mat desired = defaultPhoto();
  ASSERT_FALSE(desired.empty()) << "visp-images-data missing (scripts/install-deps.sh installs it)";
  // A similarity warp (rotation 8 deg, scale 0.9, shift): the truth for every correspondence.
  cv::Mat H = cv::getRotationMatrix2D(cv::Point2f(640, 440), 8.0, 0.9);
  H.push_back(cv::Mat((cv::Mat_<double>(1, 3) << 0, 0, 1)));
  H.at<double>(0, 2) += 25;
  H.at<double>(1, 2) -= 15;
  cv::Mat current;
  cv::warpPerspective(desired, current, H, desired.size(), cv::INTER_LINEAR, cv::BORDER_CONSTANT,
                      cv::Scalar(128, 128, 128));

  ClassicalMatcher m(GetParam());
  m.setDesired(desired);
  ClassicalTiming t;
  const Correspondences cs = m.match(current, &t);
  ASSERT_EQ(cs.size(), 24u);
  EXPECT_GE(t.candidates, 24);
  int inliers = 0;
  for (size_t i = 0; i < cs.size(); ++i) {
    const auto& c = cs[i];
    const cv::Mat p = H * (cv::Mat_<double>(3, 1) << c.desired.x(), c.desired.y(), 1.0);
    const double du = p.at<double>(0) / p.at<double>(2) - c.current.x();
    const double dv = p.at<double>(1) / p.at<double>(2) - c.current.y();
    inliers += std::hypot(du, dv) < 3.0 ? 1 : 0;
    if (i > 0) {
      EXPECT_GE(cs[i - 1].score, c.score) << "not sorted by distance";
    }
  }
  EXPECT_GE(inliers, 22) << classicalKindName(GetParam());
}

// A trial replayed alone must give the record it gave inside a sharded run: the matches of one image may not depend
// on what the process matched before (FLANN builds its randomized kd-trees from global random state).
TEST_P(ClassicalMatcherTest, MatchesDoNotDependOnEarlierCallsOrGlobalRandomState) {
  const cv::Mat desired = defaultPhoto();
  ASSERT_FALSE(desired.empty()) << "visp-images-data missing (scripts/install-deps.sh installs it)";
  auto warped = [&](double angle_deg, double scale) {
    cv::Mat H = cv::getRotationMatrix2D(cv::Point2f(640, 440), angle_deg, scale);
    cv::Mat out;
    cv::warpAffine(desired, out, H, desired.size(), cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar(128, 128, 128));
    return out;
  };
  const cv::Mat current = warped(20.0, 0.7);
  ClassicalMatcher fresh(GetParam());
  fresh.setDesired(desired);
  ClassicalTiming t_fresh;
  const Correspondences expected = fresh.match(current, &t_fresh);

  ClassicalMatcher used(GetParam());
  used.setDesired(desired);
  for (int i = 0; i < 3; ++i) {
    (void)used.match(warped(5.0 * i, 0.8), nullptr);
    std::srand(1234u + static_cast<unsigned>(i));
    cv::theRNG() = cv::RNG(987654321ull + static_cast<uint64>(i));
  }
  ClassicalTiming t_used;
  const Correspondences got = used.match(current, &t_used);
  EXPECT_EQ(t_used.candidates, t_fresh.candidates) << classicalKindName(GetParam());
  ASSERT_EQ(got.size(), expected.size());
  for (size_t i = 0; i < got.size(); ++i) {
    EXPECT_EQ(got[i].current, expected[i].current) << "match " << i;
    EXPECT_EQ(got[i].desired, expected[i].desired) << "match " << i;
    EXPECT_EQ(got[i].score, expected[i].score) << "match " << i;
  }
}

TEST_P(ClassicalMatcherTest, FeaturelessImageGivesNoMatchesNotACrash) {
  ClassicalMatcher m(GetParam());
  m.setDesired(defaultPhoto());
  const cv::Mat flat(480, 640, CV_8UC3, cv::Scalar(90, 90, 90));
  EXPECT_TRUE(m.match(flat).empty());
  ClassicalMatcher blank(GetParam());
  blank.setDesired(flat);
  EXPECT_TRUE(blank.match(defaultPhoto()).empty());
  EXPECT_THROW(blank.match(cv::Mat()), Error);
}

INSTANTIATE_TEST_SUITE_P(All, ClassicalMatcherTest,
                         ::testing::Values(ClassicalKind::Sift, ClassicalKind::Orb, ClassicalKind::Akaze),
                         [](const ::testing::TestParamInfo<ClassicalKind>& p) { return classicalKindName(p.param); });

TEST(ClassicalKind, Names) {
  EXPECT_EQ(classicalKindFromName("orb"), ClassicalKind::Orb);
  EXPECT_THROW(classicalKindFromName("surf"), Error);
}
