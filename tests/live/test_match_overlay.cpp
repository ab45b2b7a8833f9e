#include <gtest/gtest.h>

#include "artvs/live/match_overlay.h"

using namespace artvs;

namespace {

Correspondence match(double du, double dv, double cu, double cv, int tile) {
  Correspondence m;
  m.desired = {du, dv};
  m.current = {cu, cv};
  m.tile = tile;
  return m;
}

}  // namespace

TEST(MatchOverlay, DesiredLeftCurrentRightOneLinePerMatch) {
  const cv::Mat desired(60, 80, CV_8UC3, cv::Scalar(0, 0, 0));
  const cv::Mat current(50, 100, CV_8UC3, cv::Scalar(40, 40, 40));
  // A horizontal line at row 30 from desired (10, 30) to current (50, 30), i.e. canvas column 130.
  const cv::Mat out = drawMatchOverlay(desired, current, {match(10, 30, 50, 30, -1)});
  EXPECT_EQ(out.rows, 60);
  EXPECT_EQ(out.cols, 180);
  EXPECT_EQ(out.type(), CV_8UC3);
  // Coarse matches are green, on both halves of the line.
  for (const int x : {40, 100}) {
    const cv::Vec3b p = out.at<cv::Vec3b>(30, x);
    EXPECT_GT(p[1], 200) << "x " << x;
    EXPECT_LT(p[0], 60) << "x " << x;
    EXPECT_LT(p[2], 60) << "x " << x;
  }
  // Away from the line the images are copied; below the shorter current image the canvas is white.
  EXPECT_EQ(out.at<cv::Vec3b>(5, 5), cv::Vec3b(0, 0, 0));
  EXPECT_EQ(out.at<cv::Vec3b>(5, 170), cv::Vec3b(40, 40, 40));
  EXPECT_EQ(out.at<cv::Vec3b>(55, 170), cv::Vec3b(255, 255, 255));
}

TEST(MatchOverlay, TiledMatchesAreNotGreenAndTilesDiffer) {
  const cv::Mat img(60, 80, CV_8UC3, cv::Scalar(0, 0, 0));
  const cv::Mat out = drawMatchOverlay(img, img, {match(10, 15, 10, 15, 0), match(10, 45, 10, 45, 1)});
  const cv::Vec3b a = out.at<cv::Vec3b>(15, 60), b = out.at<cv::Vec3b>(45, 60);
  EXPECT_NE(a, cv::Vec3b(0, 0, 0));
  EXPECT_NE(b, cv::Vec3b(0, 0, 0));
  EXPECT_NE(a, b);
  EXPECT_FALSE(a[1] > 200 && a[0] < 60 && a[2] < 60);  // tile 0 is red-ish (hue 0), not the coarse green
}

TEST(MatchOverlay, NoMatchesIsJustTheTwoImages) {
  const cv::Mat desired(20, 30, CV_8UC3, cv::Scalar(1, 2, 3));
  const cv::Mat current(20, 40, CV_8UC3, cv::Scalar(4, 5, 6));
  const cv::Mat out = drawMatchOverlay(desired, current, {});
  ASSERT_EQ(out.size(), cv::Size(70, 20));
  EXPECT_EQ(cv::countNonZero(out(cv::Rect(0, 0, 30, 20)).reshape(1) != 0), 30 * 20 * 3);
  EXPECT_EQ(out.at<cv::Vec3b>(10, 10), cv::Vec3b(1, 2, 3));
  EXPECT_EQ(out.at<cv::Vec3b>(10, 50), cv::Vec3b(4, 5, 6));
}
