#include <gtest/gtest.h>

#include <filesystem>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "artvs/core/error.h"
#include "artvs/matching/subpixel_refinement.h"

using namespace artvs;

namespace {

cv::Mat photoOrEmpty() {
  const char* path = "/usr/share/visp-images-data/ViSP-images/Klimt/Klimt.png";
  if (!std::filesystem::exists(path)) return {};
  return cv::imread(path, cv::IMREAD_COLOR);
}

// The image moved by (dx, dy) pixels, darker and with less contrast (what NCC must not mind).
cv::Mat shifted(const cv::Mat& image, double dx, double dy) {
  const cv::Mat m = (cv::Mat_<double>(2, 3) << 1, 0, dx, 0, 1, dy);
  cv::Mat out;
  cv::warpAffine(image, out, m, image.size(), cv::INTER_CUBIC, cv::BORDER_REFLECT);
  out.convertTo(out, -1, 0.7, 20);
  return out;
}

}  // namespace

TEST(MatchRefinement, FindsAKnownSubpixelShift) {
  const cv::Mat photo = photoOrEmpty();
  if (photo.empty()) GTEST_SKIP() << "visp-images-data not installed";
  const double dx = 3.3, dy = -2.6;
  const cv::Mat current = shifted(photo, dx, dy);
  // Patch-centre pairs as the tiled phase gives them near the goal: the same pixel in both images.
  Correspondences matches;
  for (int y = 60; y < photo.rows - 60; y += 45)
    for (int x = 60; x < photo.cols - 60; x += 45) {
      Correspondence c;
      c.desired = c.current = Eigen::Vector2d(x + 0.5, y + 0.25);
      matches.push_back(c);
    }
  const Correspondences refined = refineMatches(photo, current, matches);
  ASSERT_GE(refined.size(), matches.size() * 9 / 10) << "few pairs survived the NCC threshold";
  // The parabola through the correlation peak is biased by up to about half a pixel on single windows; on average
  // it is much closer. (Before refinement every pair is off by the whole shift, 4.2 px.)
  double worst = 0, sum = 0;
  for (const Correspondence& r : refined) {
    const double e = (r.current - r.desired - Eigen::Vector2d(dx, dy)).norm();
    worst = std::max(worst, e);
    sum += e;
  }
  EXPECT_LT(sum / static_cast<double>(refined.size()), 0.2) << "px from the true shift, mean";
  EXPECT_LT(worst, 0.6) << "px from the true shift, worst";
}

TEST(MatchRefinement, DropsPairsThatDoNotLookAlikeAndKeepsPairsAtTheBorder) {
  const cv::Mat photo = photoOrEmpty();
  if (photo.empty()) GTEST_SKIP() << "visp-images-data not installed";
  cv::Mat current = photo.clone();
  cv::Mat noise(200, 200, CV_8UC3);
  cv::RNG(3).fill(noise, cv::RNG::UNIFORM, 0, 255);
  noise.copyTo(current(cv::Rect(100, 100, 200, 200)));  // the pair's counterpart is erased
  Correspondence erased, border, good;
  erased.desired = erased.current = Eigen::Vector2d(200, 200);
  border.desired = border.current = Eigen::Vector2d(5, 5);  // the template leaves the image
  good.desired = good.current = Eigen::Vector2d(photo.cols - 150, photo.rows - 150);
  const Correspondences out = refineMatches(photo, current, {erased, border, good});
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[0].current, border.current);
  EXPECT_LT((out[1].current - good.current).norm(), 0.2);
  EXPECT_THROW(refineMatches(cv::Mat(), current, {good}), Error);
  cv::Mat grey;
  cv::cvtColor(photo, grey, cv::COLOR_BGR2GRAY);
  EXPECT_THROW(refineMatches(grey, current, {good}), Error);
  MatchRefinementParams bad;
  bad.search_px = 0;
  EXPECT_THROW(refineMatches(photo, current, {good}, bad), Error);
}
