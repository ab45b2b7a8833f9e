#include <gtest/gtest.h>

#include <algorithm>
#include <functional>
#include <string>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "artvs/core/error.h"
#include "artvs/roi/feature_detector.h"
#include "artvs/roi/roi_box.h"
#include "common/test_support.h"
#include "roi_test_images.h"

using namespace artvs;
using artvs::test::expectErrorMentioning;
using artvs::test::randomTexture;

namespace {

// The frame where the reference's target lies moved by `h`, over another texture (the target alone moves).
cv::Mat frameWithTarget(const cv::Mat& reference, const cv::Mat& target_mask, const cv::Matx33d& h,
                        cv::Size size = {640, 480}) {
  cv::Mat frame = randomTexture(size, 99), warped, warped_mask;
  cv::warpPerspective(reference, warped, h, size);
  cv::warpPerspective(target_mask, warped_mask, h, size, cv::INTER_NEAREST);
  warped.copyTo(frame, warped_mask);
  return frame;
}

// The exact box: the bounding rect of the reference box's corners mapped by `h`, clipped to the frame.
cv::Rect2d warpedBox(const cv::Rect2d& box, const cv::Matx33d& h, cv::Size frame) {
  std::vector<cv::Point2d> corners{
      {box.x, box.y}, {box.x + box.width, box.y}, {box.x + box.width, box.y + box.height}, {box.x, box.y + box.height}},
      moved;
  cv::perspectiveTransform(corners, moved, cv::Mat(h));
  double x0 = moved[0].x, y0 = moved[0].y, x1 = x0, y1 = y0;
  for (const cv::Point2d& p : moved) {
    x0 = std::min(x0, p.x), y0 = std::min(y0, p.y);
    x1 = std::max(x1, p.x), y1 = std::max(y1, p.y);
  }
  return cv::Rect2d(x0, y0, x1 - x0, y1 - y0) & cv::Rect2d(0, 0, frame.width, frame.height);
}

double maskIou(const cv::Mat& a, const cv::Mat& b) {
  const int inter = cv::countNonZero((a > 0) & (b > 0)), uni = cv::countNonZero((a > 0) | (b > 0));
  return uni ? static_cast<double>(inter) / uni : 0;
}

cv::Mat boxMask(cv::Size size, const cv::Rect& box) {
  cv::Mat mask = cv::Mat::zeros(size, CV_8UC1);
  mask(box).setTo(255);
  return mask;
}

// A similarity about the box centre with a touch of perspective, then a shift.
cv::Matx33d motion(double angle_deg, double scale, double dx, double dy, cv::Point2d centre) {
  const cv::Mat r = cv::getRotationMatrix2D(centre, angle_deg, scale);
  cv::Matx33d h(r.at<double>(0, 0), r.at<double>(0, 1), r.at<double>(0, 2) + dx, r.at<double>(1, 0), r.at<double>(1, 1),
                r.at<double>(1, 2) + dy, 0, 0, 1);
  return cv::Matx33d(1, 0, 0, 0, 1, 0, 2e-4, -1e-4, 1) * h;
}

}  // namespace

TEST(FeatureDetector, FindsTheTargetMovedByAHomography) {
  const cv::Mat reference = randomTexture({640, 480}, 1);
  const cv::Rect box(200, 150, 240, 180);
  const cv::Mat mask = boxMask(reference.size(), box);
  struct Case {
    TargetFeatures features;
    cv::Matx33d h;
  };
  const cv::Point2d centre(320, 240);
  for (const Case& c : {Case{TargetFeatures::Akaze, motion(15, 0.9, 40, -30, centre)},
                        Case{TargetFeatures::Akaze, motion(-30, 1.3, -60, 20, centre)},
                        Case{TargetFeatures::Orb, motion(10, 1.1, 30, 25, centre)},
                        // A third of the target beyond the right edge: the box is clipped to the frame.
                        Case{TargetFeatures::Akaze, motion(0, 1.0, 280, 0, centre)}}) {
    FeatureDetectorParams params;
    params.features = c.features;
    FeatureTargetDetector detector(reference, cv::Rect2d(box), params);
    const cv::Mat frame = frameWithTarget(reference, mask, c.h);
    const std::vector<Detection> found = detector.detect(frame, "ignored prompt");
    ASSERT_EQ(found.size(), 1u) << detector.name();
    const cv::Rect2d expected = warpedBox(box, c.h, frame.size());
    EXPECT_GT(boxIou(found[0].box, expected), 0.95) << detector.name() << ": " << found[0].box << " vs " << expected;
    EXPECT_GT(found[0].score, 0.3);
    EXPECT_LE(found[0].score, 1.0);
    ASSERT_EQ(found[0].mask.size(), frame.size());
    ASSERT_EQ(found[0].mask.type(), CV_8UC1);
    cv::Mat expected_mask;
    cv::warpPerspective(mask, expected_mask, c.h, frame.size(), cv::INTER_NEAREST);
    EXPECT_GT(maskIou(found[0].mask, expected_mask), 0.95) << detector.name();
  }
}

TEST(FeatureDetector, MaskTargetIsFoundAndItsMaskWarped) {
  const cv::Mat reference = randomTexture({640, 480}, 2);
  cv::Mat mask = cv::Mat::zeros(reference.size(), CV_8UC1);
  cv::ellipse(mask, {320, 240}, {150, 100}, 20, 0, 360, 1, cv::FILLED);  // any non-zero value marks the target
  FeatureTargetDetector detector(reference, mask);
  EXPECT_EQ(detector.referenceBox(), maskBox(mask));
  const cv::Matx33d h = motion(-20, 0.8, 20, 30, {320, 240});
  const std::vector<Detection> found = detector.detect(frameWithTarget(reference, mask, h), {});
  ASSERT_EQ(found.size(), 1u);
  cv::Mat expected_mask;
  cv::warpPerspective(mask, expected_mask, h, reference.size(), cv::INTER_NEAREST);
  EXPECT_GT(maskIou(found[0].mask, expected_mask), 0.95);
  // The box is the warped mask's bounding box (as tight as a segmenter's), not the warped corners' of the
  // reference box, which a turned ellipse fills only partly.
  const cv::Rect2d mask_box = maskBox(expected_mask);
  EXPECT_GT(boxIou(found[0].box, mask_box), 0.95) << found[0].box << " vs " << mask_box;
  EXPECT_LT(boxIou(found[0].box, warpedBox(maskBox(mask), h, reference.size())), 0.8) << found[0].box;
}

TEST(FeatureDetector, NoTargetNoDetection) {
  const cv::Mat reference = randomTexture({640, 480}, 3);
  for (TargetFeatures features : {TargetFeatures::Akaze, TargetFeatures::Orb}) {
    FeatureDetectorParams params;
    params.features = features;
    FeatureTargetDetector detector(reference, cv::Rect2d(200, 150, 240, 180), params);
    EXPECT_TRUE(detector.detect(randomTexture({640, 480}, 4), {}).empty()) << detector.name();        // another texture
    EXPECT_TRUE(detector.detect(cv::Mat(480, 640, CV_8UC3, cv::Scalar(128, 128, 128)), {}).empty());  // flat
    // The target moved entirely out of the frame.
    EXPECT_TRUE(detector
                    .detect(frameWithTarget(reference, boxMask(reference.size(), {200, 150, 240, 180}),
                                            motion(0, 1, 500, 0, {320, 240})),
                            {})
                    .empty());
  }
}

TEST(FeatureDetector, BadInputIsAnErrorNamingIt) {
  const cv::Mat reference = randomTexture({640, 480}, 5);
  const cv::Rect2d box(200, 150, 240, 180);
  expectErrorMentioning([&] { FeatureTargetDetector(cv::Mat(), box); }, "reference image is empty");
  expectErrorMentioning([&] { FeatureTargetDetector(reference, cv::Rect2d(700, 10, 50, 50)); }, "no pixel inside");
  expectErrorMentioning([&] { FeatureTargetDetector(reference, cv::Rect2d(10, 10, 0, 50)); }, "is empty");
  expectErrorMentioning([&] { FeatureTargetDetector(reference, cv::Mat(240, 320, CV_8UC1, cv::Scalar(255))); },
                        "ROI mask is 320 x 240");
  expectErrorMentioning([&] { FeatureTargetDetector(reference, cv::Mat(480, 640, CV_8UC3, cv::Scalar(255))); },
                        "8-bit single-channel");
  expectErrorMentioning([&] { FeatureTargetDetector(reference, cv::Mat(cv::Mat::zeros(480, 640, CV_8UC1))); },
                        "no target pixel");
  expectErrorMentioning([&] { FeatureTargetDetector(cv::Mat(480, 640, CV_32FC3, cv::Scalar(0.5)), box); },
                        "must be 8-bit");
  // A flat target has no features.
  cv::Mat flat = reference.clone();
  flat(cv::Rect(box)).setTo(cv::Scalar(90, 90, 90));
  expectErrorMentioning([&] { FeatureTargetDetector(flat, cv::Rect2d(210, 160, 220, 160)); }, "fewer than min_inliers");
  FeatureDetectorParams params;
  params.min_inliers = 3;
  expectErrorMentioning([&] { FeatureTargetDetector(reference, box, params); }, "min_inliers must be at least 4");
  expectErrorMentioning([] { targetFeaturesFromName("sift"); }, "expected akaze or orb");

  FeatureTargetDetector detector(reference, box);
  expectErrorMentioning([&] { detector.detect(cv::Mat(), {}); }, "frame is empty");
  expectErrorMentioning([&] { detector.detect(cv::Mat(480, 640, CV_16UC3, cv::Scalar(1)), {}); }, "frame must be");
  EXPECT_EQ(detector.detect(cv::Mat(4, 4, CV_8UC3, cv::Scalar(0)), {}).size(), 0u);  // tiny: no features, no error
}
