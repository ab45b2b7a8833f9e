// Preprocessing: BGR -> RGB, ImageNet normalisation, resize only when the size differs.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "artvs/backbone/preprocess.h"
#include "artvs/core/error.h"

namespace artvs {
namespace {

TEST(Preprocess, ConvertsBgrToNormalisedRgbPlanes) {
  const cv::Mat bgr(2, 3, CV_8UC3, cv::Scalar(255, 0, 128));  // B = 255, G = 0, R = 128
  const ImageTensor t = preprocessImage(bgr, {3, 2});
  ASSERT_EQ(t.chw.size(), 18u);
  EXPECT_NEAR(t.chw[0], (128 / 255.0 - 0.485) / 0.229, 1e-5);  // R plane first
  EXPECT_NEAR(t.chw[6], (0 - 0.456) / 0.224, 1e-5);
  EXPECT_NEAR(t.chw[12], (1 - 0.406) / 0.225, 1e-5);
}

TEST(Preprocess, ResizesWithAreaWhenShrinkingAndCubicWhenEnlarging) {
  cv::Mat bgr(8, 8, CV_8UC3);
  cv::randu(bgr, 0, 255);
  cv::Mat area, cubic;
  cv::resize(bgr, area, {4, 4}, 0, 0, cv::INTER_AREA);
  cv::resize(bgr, cubic, {16, 16}, 0, 0, cv::INTER_CUBIC);
  const ImageTensor small = preprocessImage(bgr, {4, 4}), large = preprocessImage(bgr, {16, 16});
  EXPECT_NEAR(small.chw[5], (area.at<cv::Vec3b>(1, 1)[2] / 255.0f - 0.485f) / 0.229f, 1e-5);
  EXPECT_NEAR(large.chw[16 * 16 + 37], (cubic.at<cv::Vec3b>(2, 5)[1] / 255.0f - 0.456f) / 0.224f, 1e-5);
}

TEST(Preprocess, RejectsWrongImages) {
  EXPECT_THROW(preprocessImage(cv::Mat(), {4, 4}), Error);
  EXPECT_THROW(preprocessImage(cv::Mat(4, 4, CV_8UC1), {4, 4}), Error);
  EXPECT_THROW(preprocessImage(cv::Mat(4, 4, CV_8UC3), {0, 4}), Error);
}

}  // namespace
}  // namespace artvs
