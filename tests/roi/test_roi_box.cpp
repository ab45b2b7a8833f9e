#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include <opencv2/imgproc.hpp>

#include "artvs/core/error.h"
#include "artvs/roi/roi_box.h"

using namespace artvs;

TEST(RoiGrid, SidesFollowTheBoxAspectClampedToOneToFive) {
  struct Case {
    cv::Size2d box;
    int cols, rows, per_tile;
  };
  // S = 224, K = 24 (the reference's values).
  for (const Case& c : {Case{{100, 80}, 1, 1, 24},      // smaller than one tile
                        Case{{224, 224}, 1, 1, 24},     // exactly one tile
                        Case{{225, 224}, 2, 1, 12},     // one pixel over: a second column
                        Case{{600, 300}, 3, 2, 4},      // wide
                        Case{{300, 900}, 2, 5, 2},      // tall: ceil(900/224) = 5
                        Case{{1440, 1080}, 5, 5, 1},    // the full image: 7 x 5 clamped to 5 x 5, K_t floor(24/25) -> 1
                        Case{{2000, 150}, 5, 1, 4}}) {  // a strip
    const RoiGrid g = roiGrid(c.box, 224, 24);
    EXPECT_EQ(g.cols, c.cols) << c.box;
    EXPECT_EQ(g.rows, c.rows) << c.box;
    EXPECT_EQ(g.per_tile, c.per_tile) << c.box;
  }
  EXPECT_EQ(roiGrid({1440, 1080}, 224, 24, 7).cols, 7);  // another side limit
  EXPECT_THROW(roiGrid({0, 100}, 224, 24), Error);
  EXPECT_THROW(roiGrid({100, 100}, 0, 24), Error);
}

TEST(RoiBox, ClipPadAndPixelRect) {
  const cv::Size image(640, 480);
  EXPECT_EQ(clipBox({-10, -20, 100, 100}, image), cv::Rect2d(0, 0, 90, 80));
  EXPECT_EQ(clipBox({600, 400, 100, 100}, image), cv::Rect2d(600, 400, 40, 80));
  // Padding 0.1 of the size on each side, then clipped.
  EXPECT_EQ(padBox({100, 100, 200, 100}, 0.1, image), cv::Rect2d(80, 90, 240, 120));
  EXPECT_EQ(padBox({0, 0, 100, 100}, 0.1, image), cv::Rect2d(0, 0, 110, 110));
  EXPECT_EQ(pixelRect({10.4, 20.6, 30.2, 40.1}, image), cv::Rect(10, 20, 31, 41));
}

TEST(RoiBox, BadBoxesAreClearErrors) {
  const cv::Size image(640, 480);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (const cv::Rect2d& bad : {cv::Rect2d(10, 10, 0, 50), cv::Rect2d(10, 10, -5, 50), cv::Rect2d(700, 10, 50, 50),
                                cv::Rect2d(-100, -100, 50, 50), cv::Rect2d(nan, 0, 10, 10)}) {
    try {
      clipBox(bad, image);
      ADD_FAILURE() << "accepted " << bad;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("ROI box"), std::string::npos) << e.what();
    }
  }
}

TEST(RoiBox, MasksAreCheckedAndBoxed) {
  cv::Mat mask = cv::Mat::zeros(480, 640, CV_8UC1);
  EXPECT_THROW(maskBox(mask), Error);  // no target pixel
  cv::rectangle(mask, cv::Rect(100, 50, 200, 120), 255, cv::FILLED);
  EXPECT_EQ(maskBox(mask), cv::Rect2d(100, 50, 200, 120));
  EXPECT_NO_THROW(checkMask(mask, {640, 480}));
  EXPECT_THROW(checkMask(mask, {320, 240}), Error);                               // wrong size
  EXPECT_THROW(checkMask(cv::Mat::zeros(480, 640, CV_8UC3), {640, 480}), Error);  // wrong type
  EXPECT_THROW(checkMask(cv::Mat(), {640, 480}), Error);
}

TEST(RoiBox, IouAndDice) {
  EXPECT_DOUBLE_EQ(boxIou({0, 0, 10, 10}, {0, 0, 10, 10}), 1.0);
  EXPECT_DOUBLE_EQ(boxIou({0, 0, 10, 10}, {5, 0, 10, 10}), 50.0 / 150.0);
  EXPECT_DOUBLE_EQ(boxDice({0, 0, 10, 10}, {5, 0, 10, 10}), 0.5);
  EXPECT_DOUBLE_EQ(boxIou({0, 0, 10, 10}, {20, 20, 10, 10}), 0.0);
  EXPECT_DOUBLE_EQ(boxIou({0, 0, 0, 10}, {0, 0, 10, 10}), 0.0);
}

TEST(PatchMask, KeepsPatchesOnTheTargetOnly) {
  // A 4 x 2 grid over a 400 x 200 box whose left half is target: columns 0-1 kept, 2-3 suppressed; a patch half
  // covered is kept at the 0.5 threshold and dropped above it.
  cv::Mat mask = cv::Mat::zeros(300, 500, CV_8UC1);
  cv::rectangle(mask, cv::Rect(50, 50, 200, 200), 255, cv::FILLED);
  const std::vector<bool> keep = patchMask(mask, {50, 50, 400, 200}, 4, 2);
  const std::vector<bool> expected{true, true, false, false, true, true, false, false};
  EXPECT_EQ(keep, expected);
  cv::Mat half = cv::Mat::zeros(300, 500, CV_8UC1);
  cv::rectangle(half, cv::Rect(50, 50, 150, 200), 255, cv::FILLED);  // column 1 half covered
  EXPECT_TRUE(patchMask(half, {50, 50, 400, 200}, 4, 2, 0.5)[1]);
  EXPECT_FALSE(patchMask(half, {50, 50, 400, 200}, 4, 2, 0.6)[1]);
}

TEST(CropToImage, MapsCropPixelsBackWithOffsetAndScale) {
  // A 300 x 150 box at (100, 40) fed at 224 x 224: the crop's centre is the box's centre, its corner the box's corner.
  const cv::Rect2d box(100, 40, 300, 150);
  const cv::Point2d c = cropToImage({112, 112}, box, {224, 224});
  EXPECT_DOUBLE_EQ(c.x, 250);
  EXPECT_DOUBLE_EQ(c.y, 115);
  const cv::Point2d corner = cropToImage({0, 0}, box, {448, 224});
  EXPECT_DOUBLE_EQ(corner.x, 100);
  EXPECT_DOUBLE_EQ(corner.y, 40);
  const cv::Point2d end = cropToImage({448, 224}, box, {448, 224});
  EXPECT_DOUBLE_EQ(end.x, 400);
  EXPECT_DOUBLE_EQ(end.y, 190);
}
