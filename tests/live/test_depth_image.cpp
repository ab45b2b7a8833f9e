#include <cmath>
#include <limits>
#include <vector>

#include <gtest/gtest.h>

#include "artvs/core/error.h"
#include "artvs/live/depth_image.h"

using namespace artvs;

namespace {

const float kNaN = std::numeric_limits<float>::quiet_NaN();

CameraIntrinsics camera() { return {500, 500, 160, 120, 320, 240}; }

cv::Mat goodImage() { return cv::Mat(240, 320, CV_8UC3, cv::Scalar(10, 20, 30)); }
cv::Mat goodDepth() { return cv::Mat(240, 320, CV_32FC1, cv::Scalar(0.5)); }

}  // namespace

TEST(DepthImage, MillimetresBecomeMetres) {
  cv::Mat mm(2, 3, CV_16UC1, cv::Scalar(0));
  mm.at<uint16_t>(0, 0) = 1234;
  mm.at<uint16_t>(1, 2) = 65535;
  const cv::Mat m = depthToMetres(mm);
  ASSERT_EQ(m.type(), CV_32FC1);
  ASSERT_EQ(m.size(), mm.size());
  EXPECT_FLOAT_EQ(m.at<float>(0, 0), 1.234f);
  EXPECT_FLOAT_EQ(m.at<float>(1, 2), 65.535f);
  EXPECT_EQ(m.at<float>(0, 1), 0.0f);  // 0 = no reading stays invalid
}

TEST(DepthImage, MetresAreSharedNotCopied) {
  const cv::Mat m = goodDepth();
  const cv::Mat out = depthToMetres(m);
  EXPECT_EQ(out.data, m.data);
  EXPECT_EQ(out.type(), CV_32FC1);
}

TEST(DepthImage, OtherEncodingsAreRefused) {
  EXPECT_THROW(depthToMetres(cv::Mat(4, 4, CV_8UC1, cv::Scalar(1))), Error);
  EXPECT_THROW(depthToMetres(cv::Mat(4, 4, CV_32FC3, cv::Scalar(1))), Error);
  EXPECT_THROW(depthToMetres(cv::Mat(4, 4, CV_64FC1, cv::Scalar(1))), Error);
}

TEST(DepthImage, GoodFrameHasNoProblem) {
  EXPECT_EQ(frameProblem(goodImage(), goodDepth(), camera()), "");
  EXPECT_EQ(frameProblem(cv::Mat(240, 320, CV_8UC1, cv::Scalar(5)), goodDepth(), camera()), "");  // mono8
  // One valid pixel among invalid ones is enough.
  cv::Mat depth(240, 320, CV_32FC1, cv::Scalar(0));
  depth.at<float>(239, 319) = 0.7f;
  EXPECT_EQ(frameProblem(goodImage(), depth, camera()), "");
}

TEST(DepthImage, EachFrameProblemIsNamed) {
  EXPECT_EQ(frameProblem(cv::Mat(), goodDepth(), camera()), "empty_image");
  EXPECT_EQ(frameProblem(cv::Mat(240, 320, CV_16UC3, cv::Scalar(1)), goodDepth(), camera()), "bad_image_encoding");
  EXPECT_EQ(frameProblem(cv::Mat(240, 320, CV_8UC4, cv::Scalar(1)), goodDepth(), camera()), "bad_image_encoding");
  EXPECT_EQ(frameProblem(goodImage(), cv::Mat(240, 320, CV_16UC1, cv::Scalar(500)), camera()), "bad_depth_encoding");
  EXPECT_EQ(frameProblem(goodImage(), cv::Mat(), camera()), "bad_depth_encoding");
  EXPECT_EQ(frameProblem(goodImage(), cv::Mat(120, 160, CV_32FC1, cv::Scalar(0.5)), camera()), "depth_size_mismatch");
  CameraIntrinsics wrong = camera();
  wrong.width = 640;
  EXPECT_EQ(frameProblem(goodImage(), goodDepth(), wrong), "camera_info_mismatch");
  wrong = camera();
  wrong.height = 480;
  EXPECT_EQ(frameProblem(goodImage(), goodDepth(), wrong), "camera_info_mismatch");
  EXPECT_EQ(frameProblem(goodImage(), goodDepth(), CameraIntrinsics{}), "camera_info_mismatch");  // no fx
  EXPECT_EQ(frameProblem(goodImage(), cv::Mat(240, 320, CV_32FC1, cv::Scalar(kNaN)), camera()), "no_valid_depth");
  EXPECT_EQ(frameProblem(goodImage(), cv::Mat(240, 320, CV_32FC1, cv::Scalar(0)), camera()), "no_valid_depth");
  EXPECT_EQ(frameProblem(goodImage(), cv::Mat(240, 320, CV_32FC1, cv::Scalar(-1)), camera()), "no_valid_depth");
}

TEST(DepthImage, MedianDepthIgnoresInvalidAndOutsidePixels) {
  // A view into a larger map of valid 9 m depths: a pixel outside the view that were read would count 9 m.
  cv::Mat surround(20, 20, CV_32FC1, cv::Scalar(9.0));
  cv::Mat depth = surround(cv::Rect(5, 5, 10, 10));
  depth.setTo(0);
  depth.at<float>(1, 1) = 0.4f;
  depth.at<float>(2, 2) = 0.6f;
  depth.at<float>(3, 3) = 0.5f;
  depth.at<float>(4, 4) = kNaN;
  depth.at<float>(5, 5) = std::numeric_limits<float>::infinity();
  // (u, v) = (column, row); the invalid, zero and outside pixels would drag the median off 0.5 if counted.
  const std::vector<Eigen::Vector2d> pixels = {{1, 1},  {2, 2},  {3, 3},  {4, 4},  {5, 5},     {6, 6},
                                               {-1, 3}, {3, -1}, {3, 10}, {10, 3}, {2.8, 3.2}, {9.6, 2}};
  EXPECT_NEAR(medianDepthAt(depth, pixels), 0.5, 1e-7);
  // Pixels are rounded to the nearest: (2.8, 3.2) is (3, 3).
  EXPECT_NEAR(medianDepthAt(depth, {{2.8, 3.2}}), 0.5, 1e-7);
  EXPECT_NEAR(medianDepthAt(depth, {{1, 1}, {2, 2}, {2, 2}}), 0.6, 1e-7);
}

TEST(DepthImage, MedianDepthIsNaNWithoutValidPixels) {
  cv::Mat depth(10, 10, CV_32FC1, cv::Scalar(kNaN));
  depth.at<float>(0, 0) = 0;
  EXPECT_TRUE(std::isnan(medianDepthAt(depth, {{0, 0}, {5, 5}, {-3, 2}, {20, 1}})));
  EXPECT_TRUE(std::isnan(medianDepthAt(goodDepth(), {})));
}
